// SPDX-License-Identifier: MIT
// Meshes and organized scans with known structure, for the mesh tests.
#pragma once

#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/tri_mesh.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace colorsurf::test
{

/// A rows × cols planar grid in z = 0 (spacing 1, x along a row), two triangles per cell,
/// counter-clockwise seen from +z, colors from the position.
inline TriMesh grid_mesh(std::uint32_t rows, std::uint32_t cols)
{
    TriMesh m;
    for (std::uint32_t r = 0; r < rows; ++r)
        for (std::uint32_t c = 0; c < cols; ++c)
        {
            m.positions.emplace_back(float(c), float(r), 0.0f);
            m.colors.push_back({std::uint8_t(c * 7), std::uint8_t(r * 11), 128});
        }
    for (std::uint32_t r = 0; r + 1 < rows; ++r)
        for (std::uint32_t c = 0; c + 1 < cols; ++c)
        {
            const std::uint32_t a = r * cols + c;
            m.faces.push_back({a, a + 1, a + cols + 1});
            m.faces.push_back({a, a + cols + 1, a + cols});
        }
    return m;
}

/// A closed UV sphere of radius `radius` about the origin: `rings` latitude bands (poles are
/// single vertices), `segments` around; outward counter-clockwise faces.
inline TriMesh uv_sphere(std::uint32_t rings, std::uint32_t segments, float radius = 1.0f)
{
    const double pi = 3.14159265358979323846;
    TriMesh m;
    m.positions.emplace_back(0.0f, 0.0f, radius);
    for (std::uint32_t i = 1; i < rings; ++i)
    {
        const double theta = pi * i / rings;
        for (std::uint32_t j = 0; j < segments; ++j)
        {
            const double phi = 2.0 * pi * j / segments;
            m.positions.emplace_back(float(radius * std::sin(theta) * std::cos(phi)),
                                     float(radius * std::sin(theta) * std::sin(phi)),
                                     float(radius * std::cos(theta)));
        }
    }
    m.positions.emplace_back(0.0f, 0.0f, -radius);
    const std::uint32_t south = std::uint32_t(m.positions.size() - 1);
    auto at = [&](std::uint32_t ring, std::uint32_t j)
    { return 1 + (ring - 1) * segments + j % segments; };
    for (std::uint32_t j = 0; j < segments; ++j)
        m.faces.push_back({0, at(1, j), at(1, j + 1)});
    for (std::uint32_t i = 1; i + 1 < rings; ++i)
        for (std::uint32_t j = 0; j < segments; ++j)
        {
            m.faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            m.faces.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    for (std::uint32_t j = 0; j < segments; ++j)
        m.faces.push_back({at(rings - 1, j), south, at(rings - 1, j + 1)});
    return m;
}

/// A closed icosphere of radius 1: an icosahedron whose faces are split in four `levels`
/// times, new vertices pushed onto the sphere (near-equilateral triangles everywhere, unlike a
/// UV sphere's thin polar ones); outward counter-clockwise faces. 20 * 4^levels faces.
inline TriMesh icosphere(std::uint32_t levels)
{
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    TriMesh m;
    for (const auto& p : {Vec3f(-1, t, 0), Vec3f(1, t, 0), Vec3f(-1, -t, 0), Vec3f(1, -t, 0),
                          Vec3f(0, -1, t), Vec3f(0, 1, t), Vec3f(0, -1, -t), Vec3f(0, 1, -t),
                          Vec3f(t, 0, -1), Vec3f(t, 0, 1), Vec3f(-t, 0, -1), Vec3f(-t, 0, 1)})
        m.positions.push_back(p.normalized());
    m.faces = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
               {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
               {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (std::uint32_t level = 0; level < levels; ++level)
    {
        std::vector<std::pair<std::uint64_t, std::uint32_t>> midpoints; // edge key -> vertex
        auto midpoint = [&](std::uint32_t a, std::uint32_t b)
        {
            const std::uint64_t key =
                (std::uint64_t(std::min(a, b)) << 32) | std::uint64_t(std::max(a, b));
            for (const auto& [k, v] : midpoints)
                if (k == key)
                    return v;
            m.positions.push_back((m.positions[a] + m.positions[b]).normalized());
            const auto v = std::uint32_t(m.positions.size() - 1);
            midpoints.emplace_back(key, v);
            return v;
        };
        std::vector<Face> faces;
        for (const Face& f : m.faces)
        {
            const std::uint32_t ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]),
                                ca = midpoint(f[2], f[0]);
            faces.push_back({f[0], ab, ca});
            faces.push_back({f[1], bc, ab});
            faces.push_back({f[2], ca, bc});
            faces.push_back({ab, bc, ca});
        }
        m.faces = std::move(faces);
    }
    return m;
}

/// An organized scan of the plane y = 0 seen from -y: `lines` columns at x = line, each of
/// `points` samples at z = sample index, spacing 1 (x and z), with sample indices.
inline ScanCloud grid_scan(std::uint32_t lines, std::uint32_t points, bool sample_index = true)
{
    ScanCloud cloud;
    cloud.mode = ScanMode::Translating;
    for (std::uint32_t k = 0; k < lines; ++k)
    {
        for (std::uint32_t i = 0; i < points; ++i)
        {
            cloud.positions.emplace_back(float(k), 0.0f, float(i));
            cloud.colors.push_back({std::uint8_t(k), std::uint8_t(i), 7});
            if (sample_index)
                cloud.sample_index.push_back(i);
        }
        cloud.end_line();
    }
    return cloud;
}

/// Interior edges whose two faces fold back on each other (normals more than 120 degrees
/// apart), as ../shared/tools/meshmeasure.py folds counts them.
inline std::size_t folds(std::span<const Vec3f> pos, std::span<const Face> faces)
{
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> edge_faces;
    for (std::size_t f = 0; f < faces.size(); ++f)
        for (int k = 0; k < 3; ++k)
        {
            const std::uint32_t a = faces[f][k], b = faces[f][(k + 1) % 3];
            edge_faces[{std::min(a, b), std::max(a, b)}].push_back(f);
        }
    auto normal = [&](const Face& f)
    {
        const Vec3d a = pos[f[0]].cast<double>();
        return (pos[f[1]].cast<double>() - a).cross(pos[f[2]].cast<double>() - a).normalized();
    };
    std::size_t n = 0;
    for (const auto& [edge, fs] : edge_faces)
        n += fs.size() == 2 && normal(faces[fs[0]]).dot(normal(faces[fs[1]])) < -0.5;
    return n;
}

inline std::size_t folds(const TriMesh& m)
{
    return folds(m.positions, m.faces);
}

/// A Stanford-style range_grid PLY (ascii, no viewpoint) of rows × cols samples of the bumpy
/// bowl z = 0.3 (x² + y²) + 0.05 sin(5x) cos(4y) - 0.15 over [-1, 1]², seen from +z: as the
/// format has it, rows run upwards (+y) and columns rightwards (+x) as the scanner saw them.
/// The object is about the origin (inside its box, so no scanner position). Every seventh
/// cell holds no sample, and the vertices are stored in reverse order.
inline std::string bowl_range_grid_ply(std::uint32_t rows, std::uint32_t cols)
{
    std::vector<std::string> vertices;
    std::vector<int> cell_vertex(std::size_t{rows} * cols, -1);
    const std::size_t cells = cell_vertex.size();
    for (std::size_t cell = 0; cell < cells; ++cell)
    {
        if (cell % 7 == 3)
            continue;
        const double x = -1.0 + 2.0 * double(cell % cols) / (cols - 1);
        const double y = -1.0 + 2.0 * double(cell / cols) / (rows - 1);
        const double z = 0.3 * (x * x + y * y) + 0.05 * std::sin(5 * x) * std::cos(4 * y) - 0.15;
        cell_vertex[cell] = int(vertices.size());
        vertices.push_back(std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z));
    }
    const int n = int(vertices.size());
    std::string ply =
        "ply\nformat ascii 1.0\nobj_info is_mesh 0\nobj_info num_cols " + std::to_string(cols) +
        "\nobj_info num_rows " + std::to_string(rows) + "\nelement vertex " + std::to_string(n) +
        "\nproperty float x\nproperty float y\nproperty float z\n"
        "element range_grid " +
        std::to_string(cells) + "\nproperty list uchar int vertex_indices\nend_header\n";
    for (int v = n - 1; v >= 0; --v) // stored in reverse: vertex k is the (n-1-k)-th made
        ply += vertices[std::size_t(v)] + "\n";
    for (const int v : cell_vertex)
        ply += v < 0 ? std::string("0\n") : "1 " + std::to_string(n - 1 - v) + "\n";
    return ply;
}

} // namespace colorsurf::test
