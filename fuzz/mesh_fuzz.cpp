// SPDX-License-Identifier: MIT
// libFuzzer target: random small meshes through every mesh algorithm (smoothing with each
// method and weight, subdivision with each method). Any mesh that validates must come out
// with finite positions and valid faces; only colorsurf::Error may be thrown.
#include "colorsurf/core/error.h"
#include "colorsurf/mesh/smooth.h"
#include "colorsurf/mesh/subdivide.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace
{

// Bytes -> a mesh of up to 64 vertices on a small integer lattice (so copies, collinear and
// degenerate faces are common) and up to 128 faces, and the algorithm's choices.
struct Reader
{
    const std::uint8_t* data;
    std::size_t size;
    std::size_t at = 0;
    std::uint8_t next() { return at < size ? data[at++] : 0; }
};

void check(const colorsurf::TriMesh& m)
{
    for (const auto& p : m.positions)
        if (!p.allFinite())
            __builtin_trap();
    for (const auto& f : m.faces)
        for (const auto v : f)
            if (v >= m.positions.size())
                __builtin_trap();
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace colorsurf;
    Reader r{data, size};
    const std::uint8_t choice = r.next();
    TriMesh m;
    const std::size_t vertices = 3 + r.next() % 62;
    for (std::size_t i = 0; i < vertices; ++i)
        m.positions.emplace_back(float(r.next() % 8), float(r.next() % 8), float(r.next() % 4));
    if (choice & 0x80)
        for (std::size_t i = 0; i < vertices; ++i)
            m.colors.push_back({r.next(), r.next(), r.next()});
    const std::size_t faces = r.next() % 128;
    for (std::size_t i = 0; i < faces; ++i)
        m.faces.push_back({static_cast<std::uint32_t>(r.next() % vertices),
                           static_cast<std::uint32_t>(r.next() % vertices),
                           static_cast<std::uint32_t>(r.next() % vertices)});
    if (choice & 0x40)
        m.normals.assign(vertices, Vec3f(0, 0, 1));
    try
    {
        if (choice & 0x20)
        {
            mesh::SubdivideParams p;
            p.method = static_cast<mesh::SubdivideMethod>(choice % 3);
            p.steps = 1 + (choice >> 2) % 2;
            p.min_edge = p.method == mesh::SubdivideMethod::Loop ? 0.0 : double(r.next() % 4);
            (void)mesh::subdivide(m, p);
        }
        else
        {
            mesh::MeshSmoothParams p;
            p.method = static_cast<mesh::SmoothMethod>(choice % 3);
            p.weights = static_cast<mesh::SmoothWeights>((choice >> 2) % 3);
            p.implicit = (choice >> 4) & 1;
            p.iterations = 1 + r.next() % 4;
            p.step = double(r.next() % 16) * 0.5;
            p.smooth_boundary = r.next() & 1;
            (void)mesh::smooth_mesh(m, p);
        }
        check(m);
    }
    catch (const Error&)
    {
    }
    return 0;
}
