// SPDX-License-Identifier: MIT
// Meshes and organized scans with known structure, for the mesh tests.
#pragma once

#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/tri_mesh.h"

#include <cmath>
#include <cstdint>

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

} // namespace colorsurf::test
