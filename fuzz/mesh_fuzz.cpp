// SPDX-License-Identifier: MIT
// libFuzzer target: random small meshes through every mesh algorithm (smoothing with each
// method and weight, subdivision with each method, decimation, the surface metrics). Any mesh
// that validates must come out with finite positions and valid faces, and metrics finite; only
// colorsurf::Error may be thrown.
#include "colorsurf/core/error.h"
#include "colorsurf/mesh/decimate.h"
#include "colorsurf/mesh/metrics.h"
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
    const std::uint8_t family = r.next() % 4; // smoothing, subdivision, decimation, metrics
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
        if (family == 2)
        {
            mesh::DecimateParams p;
            p.faces = r.next() % 64;
            p.ratio = double(r.next() % 5) * 0.25;
            p.max_error = double(r.next() % 4) * 0.5;
            p.color = static_cast<mesh::DecimateColor>(choice & 1);
            p.color_weight = double(r.next() % 3);
            const std::uint8_t boundary = r.next();
            p.color_boundary = boundary & 1;
            p.color_metric = static_cast<ColorMetric>((boundary >> 1) % 3);
            p.tau = double(boundary >> 3) * 8.0; // 0 (the metric's default) .. 248
            if (boundary & 4) // the scan's color-boundary flags, as the mesh step sets them
                for (std::size_t i = 0; i < vertices; ++i)
                    m.flags.push_back(r.next() & 1);
            p.pair_distance = double(r.next() % 4) * 0.5; // zip cracks (0: none); read last
            (void)mesh::decimate(m, p);
        }
        else if (family == 3)
        {
            TriMesh other = m;
            for (auto& q : other.positions)
                q.z() += float(r.next() % 3) * 0.5f;
            if (r.next() & 1)
                other.faces.clear(); // a cloud
            const auto c = mesh::compare_surfaces(m, other, {.samples = 1 + r.next() % 200u});
            if (!std::isfinite(c.hausdorff) || !std::isfinite(c.mean_distance) || c.hausdorff < 0 ||
                (c.color_error && !std::isfinite(c.color_error->p95)))
                __builtin_trap();
        }
        else if (family == 1)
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
