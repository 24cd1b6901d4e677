// SPDX-License-Identifier: MIT
// Fixtures shared by the mesh format tests: a colored grid mesh with known content, and
// comparisons of what a reader gave back with what was written.
#pragma once

#include "colorsurf/io/options.h"

#include <cstdint>
#include <gtest/gtest.h>
#include <vector>

namespace colorsurf::test
{

struct GridParams
{
    int nx = 7;                   ///< vertices per row
    int ny = 5;                   ///< rows
    bool colors = true;           ///< spread over 0..255
    bool normals = false;         ///< unit normals
    Vec3d origin = Vec3d::Zero(); ///< global shift
    float spacing = 0.1234567f;   ///< not a round number, so text must carry every digit
};

/// A wavy height field: (nx - 1) * (ny - 1) * 2 triangles, counter-clockwise seen from +z.
inline io::Geometry grid_mesh(const GridParams& p = {})
{
    io::Geometry g;
    ScanCloud& c = g.points;
    c.origin = p.origin;
    for (int j = 0; j < p.ny; ++j)
        for (int i = 0; i < p.nx; ++i)
        {
            const float x = static_cast<float>(i) * p.spacing;
            const float y = static_cast<float>(j) * p.spacing * 1.5f;
            c.positions.emplace_back(x, y, 0.01f * static_cast<float>((i * 7 + j * 3) % 5));
            const int k = j * p.nx + i;
            if (p.colors)
                c.colors.push_back({static_cast<std::uint8_t>(k * 37 % 256),
                                    static_cast<std::uint8_t>(255 - k * 11 % 256),
                                    static_cast<std::uint8_t>(k * 101 % 256)});
            if (p.normals)
                c.normals.push_back(
                    Vec3f(0.1f * static_cast<float>(i % 3), -0.2f, 1.0f).normalized());
        }
    c.end_line();
    for (int j = 0; j + 1 < p.ny; ++j)
        for (int i = 0; i + 1 < p.nx; ++i)
        {
            const auto v = static_cast<std::uint32_t>(j * p.nx + i);
            const auto w = static_cast<std::uint32_t>(p.nx);
            g.faces.push_back({v, v + 1, v + w + 1});
            g.faces.push_back({v, v + w + 1, v + w});
        }
    return g;
}

/// Same vertices in the same order (within `tolerance` in world coordinates), same faces.
inline void expect_same_mesh(const io::Geometry& back, const io::Geometry& g, double tolerance)
{
    ASSERT_EQ(back.points.size(), g.points.size());
    for (std::size_t i = 0; i < g.points.size(); ++i)
        ASSERT_LE((back.points.world(i) - g.points.world(i)).norm(), tolerance) << "vertex " << i;
    EXPECT_EQ(back.faces, g.faces);
}

/// Every 8-bit value of one channel on its own triangle (three vertices of one color), for
/// formats that store colors per face.
inline io::Geometry color_ramp()
{
    io::Geometry g;
    ScanCloud& c = g.points;
    for (int k = 0; k < 256; ++k)
    {
        const auto v = static_cast<std::uint8_t>(k);
        const Rgb8 color{v, static_cast<std::uint8_t>(255 - k), static_cast<std::uint8_t>(k / 2)};
        const auto base = static_cast<std::uint32_t>(c.size());
        const float x = static_cast<float>(k);
        c.positions.insert(c.positions.end(),
                           {Vec3f(x, 0, 0), Vec3f(x + 0.5f, 0, 0), Vec3f(x, 1, 0)});
        c.colors.insert(c.colors.end(), {color, color, color});
        g.faces.push_back({base, base + 1, base + 2});
    }
    c.end_line();
    return g;
}

} // namespace colorsurf::test
