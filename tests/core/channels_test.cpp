// SPDX-License-Identifier: MIT
// The vertex-channel helper (core/channels.h): each channel blends by its kind, and every
// container carries every channel it holds through copies, merges, splits and compaction.
#include "colorsurf/core/channels.h"
#include "colorsurf/core/error.h"
#include "colorsurf/core/half_edge_mesh.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/tri_mesh.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <set>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

// Two vertices that differ in every channel.
TriMesh two_vertices()
{
    TriMesh m;
    m.positions = {{0, 0, 0}, {4, 0, 0}};
    m.colors = {{0, 100, 255}, {255, 101, 0}};
    m.normals = {{1, 0, 0}, {0, 1, 0}};
    m.intensity = {10.0f, 30.0f};
    m.flags = {0b011, 0b110};
    return m;
}

TEST(Channels, ALerpBlendsEachChannelByItsKind)
{
    TriMesh m = two_vertices();
    append_lerp(m, m, 0, 1, 0.25);
    ASSERT_EQ(m.vertex_count(), 3u);
    EXPECT_NO_THROW(validate(m));
    EXPECT_EQ(m.positions[2], Vec3f(1, 0, 0));
    EXPECT_EQ(m.colors[2], (Rgb8{64, 100, 191})) << "rounded to the nearest value";
    EXPECT_NEAR(m.normals[2].norm(), 1.0f, 1e-6f) << "a direction stays unit length";
    EXPECT_GT(m.normals[2].x(), m.normals[2].y()) << "nearer the first end";
    EXPECT_FLOAT_EQ(m.intensity[2], 15.0f);
    EXPECT_EQ(m.flags[2], 0b010) << "the bits both ends share";
}

TEST(Channels, AMeanAveragesAndStandsForTheMemberNearestIt)
{
    ScanCloud c;
    c.positions = {{0, 0, 0}, {1, 0, 0}, {5, 0, 0}};
    c.colors = {{0, 0, 0}, {30, 0, 0}, {90, 0, 0}};
    c.normals = {{0, 0, 1}, {0, 0, 1}, {0, 1, 0}};
    c.sample_index = {7, 8, 9};
    c.line_break = {0, 1, 0};
    c.end_line();
    ScanCloud out;
    resize_channels(out, c, 1);
    const std::size_t nearest = set_mean(out, 0, c, IndexRange{0, 3});
    EXPECT_EQ(nearest, 1u) << "x = 1 is nearest the mean x = 2";
    EXPECT_EQ(out.positions[0], Vec3f(2, 0, 0));
    EXPECT_EQ(out.colors[0], (Rgb8{40, 0, 0}));
    EXPECT_NEAR(out.normals[0].norm(), 1.0f, 1e-6f);
    EXPECT_EQ(out.sample_index[0], 8u) << "an index is taken, not averaged";
    EXPECT_EQ(out.line_break[0], 1) << "a flag any member has";
    EXPECT_TRUE(out.intensity.empty()) << "a channel the input lacks stays absent";
}

TEST(Channels, CloudAndMeshCarryTheChannelsTheyShare)
{
    ScanCloud c;
    c.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    c.colors = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
    c.intensity = {0.5f, 1.5f, 2.5f};
    c.sample_index = {0, 1, 2};
    c.end_line();
    const TriMesh m = to_tri_mesh(c, {{0, 1, 2}});
    EXPECT_EQ(m.colors, c.colors);
    EXPECT_EQ(m.intensity, c.intensity) << "intensity reaches the mesh";
    const ScanCloud back = to_scan_cloud(m);
    EXPECT_EQ(back.positions, c.positions);
    EXPECT_EQ(back.intensity, c.intensity);
    EXPECT_TRUE(back.sample_index.empty()) << "a mesh holds no sample indices";
}

TEST(Channels, AChannelOfTheWrongSizeIsNamed)
{
    TriMesh m = two_vertices();
    m.intensity.push_back(1.0f);
    EXPECT_THAT([&] { validate(m); },
                ThrowsMessage<InvalidInput>(HasSubstr("TriMesh.intensity has 3 values")));
    ScanCloud c;
    c.positions = {{0, 0, 0}};
    c.line_break = {0, 0};
    c.end_line();
    EXPECT_THAT([&] { validate(c); },
                ThrowsMessage<InvalidInput>(HasSubstr("ScanCloud.line_break has 2 values")));
}

TEST(Channels, SelectPointsReturnsBirthIndices)
{
    ScanCloud c;
    for (int i = 0; i < 6; ++i)
        c.positions.emplace_back(float(i), 0.0f, 0.0f);
    c.end_line();
    Keep keep(6, 1);
    keep[0] = keep[3] = 0;
    SelectStats stats;
    const ScanCloud out = select_points(c, keep, &stats);
    ASSERT_EQ(stats.birth.size(), out.size());
    for (std::size_t i = 0; i < out.size(); ++i)
        EXPECT_EQ(out.positions[i], c.positions[stats.birth[i]]);
    EXPECT_EQ(stats.birth, (std::vector<std::uint32_t>{1, 2, 4, 5}));
}

// A fan of four triangles around vertex 0, every channel set.
TriMesh fan()
{
    TriMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
    m.faces = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}};
    for (std::uint8_t i = 0; i < 5; ++i)
    {
        m.colors.push_back({i, i, i});
        m.normals.emplace_back(0.0f, 0.0f, 1.0f);
        m.intensity.push_back(float(i));
        m.flags.push_back(i);
    }
    return m;
}

TEST(Channels, HalfEdgeMeshCarriesEveryChannelThereAndBack)
{
    const HalfEdgeMesh m = build_half_edge_mesh(fan());
    EXPECT_EQ(m.intensity, fan().intensity);
    EXPECT_EQ(m.flags, fan().flags) << "the mesh's flags, not zeros";
    const TriMesh out = to_tri_mesh(m);
    EXPECT_EQ(out.positions, fan().positions);
    EXPECT_EQ(out.colors, fan().colors);
    EXPECT_EQ(out.normals, fan().normals);
    EXPECT_EQ(out.intensity, fan().intensity);
    EXPECT_EQ(out.flags, fan().flags);
    EXPECT_EQ(out.faces, fan().faces);
}

} // namespace
} // namespace colorsurf
