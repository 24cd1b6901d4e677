// SPDX-License-Identifier: MIT
#include "colorsurf/core/line_breaks.h"
#include "support/mesh_fixtures.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <numeric>
#include <random>

namespace colorsurf
{
namespace
{

using test::grid_scan;

std::size_t count(const std::vector<std::uint8_t>& v)
{
    std::size_t n = 0;
    for (auto f : v)
        n += f != 0;
    return n;
}

TEST(LineBreaks, MissingSamplesAreBreaks)
{
    ScanCloud full = grid_scan(4, 20);
    Keep keep(full.size(), 1);
    keep[1 * 20 + 7] = keep[1 * 20 + 8] = 0; // line 1 misses samples 7, 8
    const ScanCloud cloud = select_points(full, keep);
    const auto breaks = find_line_breaks(cloud);
    ASSERT_EQ(breaks.size(), cloud.size());
    EXPECT_EQ(count(breaks), 1u);
    EXPECT_EQ(breaks[20 + 7], 1); // the point after the hole (sample 9)
    EXPECT_EQ(cloud.sample_index[20 + 7], 9u);
}

TEST(LineBreaks, JumpsAreBreaksAndSpikesAreNot)
{
    ScanCloud cloud = grid_scan(3, 40, /*sample_index=*/false);
    // Line 0: a jump of 20 spacings in depth from sample 20 on (another surface).
    for (std::size_t i = 20; i < 40; ++i)
        cloud.positions[i].y() = 20.0f;
    // Line 1: a single-point spike and a two-point spike, 30 spacings high, that come back.
    cloud.positions[40 + 10].y() = 30.0f;
    cloud.positions[40 + 25].y() = 30.0f;
    cloud.positions[40 + 26].y() = 31.0f;
    const auto breaks = find_line_breaks(cloud);
    EXPECT_EQ(breaks[20], 1);
    EXPECT_EQ(count(breaks), 1u) << "spikes go out and come back: no break";
}

TEST(LineBreaks, FollowSpacingThatGrowsWithRange)
{
    // A scanner at the origin looking along +z: lines of samples at a constant angular step,
    // on a slanted plane whose range grows 4x along each line. No step is a break, though the
    // far steps are 4x the median step; a gap of 6 missing samples at the near end is one.
    ScanCloud cloud;
    const double step = 0.002; // radians
    for (int row = 0; row < 5; ++row)
    {
        for (int col = 0; col < 400; ++col)
        {
            if (row == 2 && col >= 10 && col < 17)
                continue; // dropped geometrically: no sample index
            const double ax = (col - 200) * step;
            const double ay = (row - 2) * step;
            const Vec3d dir = Vec3d(std::tan(ax), std::tan(ay), 1.0).normalized();
            // plane through (0, 0, 2) slanted: range from ~1 m to ~4 m along the line
            const Vec3d n = Vec3d(-0.9, 0.0, 0.45).normalized();
            const double t = (n.dot(Vec3d(0, 0, 2))) / n.dot(dir);
            cloud.positions.push_back((t * dir).cast<float>());
        }
        cloud.end_line();
    }
    ASSERT_TRUE(scanner_position(cloud).has_value());
    const float first = cloud.positions[1].norm(), last = cloud.positions[399].norm();
    ASSERT_GT(std::max(first, last) / std::min(first, last), 3.0f);
    const auto breaks = find_line_breaks(cloud);
    EXPECT_EQ(count(breaks), 1u);
    EXPECT_EQ(breaks[2 * 400 + 10], 1);
}

TEST(LineBreaks, SelectPointsMovesABreakToTheNextKeptPoint)
{
    ScanCloud cloud = grid_scan(2, 10);
    cloud.line_break.assign(cloud.size(), 0);
    cloud.line_break[5] = 1;
    Keep keep(cloud.size(), 1);
    keep[5] = keep[6] = 0; // the point with the break and the next one
    keep[10] = 0;          // line 1's first point
    const ScanCloud out = select_points(cloud, keep);
    ASSERT_EQ(out.line_break.size(), out.size());
    EXPECT_EQ(out.line_break[5], 1); // sample 7 now carries the break
    EXPECT_EQ(out.sample_index[5], 7u);
    EXPECT_EQ(count(out.line_break), 1u);
    EXPECT_EQ(out.line_break[out.line_offsets[1]], 0) << "a line's first point breaks nothing";
}

TEST(LineBreaks, EnsureKeepsExistingBreaks)
{
    ScanCloud cloud = grid_scan(2, 10);
    cloud.line_break.assign(cloud.size(), 0);
    cloud.line_break[3] = 1;
    ensure_line_breaks(cloud);
    EXPECT_EQ(count(cloud.line_break), 1u);
    ScanCloud fresh = grid_scan(2, 10);
    ensure_line_breaks(fresh);
    EXPECT_EQ(fresh.line_break.size(), fresh.size());
    EXPECT_EQ(count(fresh.line_break), 0u);
}

// One line holding a whole grid in storage order: `rows` rows of `cols` points, spacing 1,
// on a gently bumpy surface.
ScanCloud one_line_grid(std::uint32_t rows, std::uint32_t cols)
{
    ScanCloud cloud;
    for (std::uint32_t r = 0; r < rows; ++r)
        for (std::uint32_t c = 0; c < cols; ++c)
            cloud.positions.emplace_back(
                float(c), float(r), 0.3f * std::sin(0.2f * float(c)) * std::cos(0.3f * float(r)));
    cloud.line_offsets = {0, std::uint32_t(cloud.size())};
    return cloud;
}

TEST(Unorganized, ACloudStoredInNoScanOrderIs)
{
    ScanCloud cloud = one_line_grid(40, 50);
    std::mt19937 rng(7);
    std::shuffle(cloud.positions.begin(), cloud.positions.end(), rng);
    EXPECT_TRUE(is_unorganized(cloud));
}

TEST(Unorganized, AProfileAGridInRowOrderAndScanLinesAreNot)
{
    // A single profile, with noise: consecutive points are neighbours.
    ScanCloud profile;
    std::mt19937 rng(3);
    std::normal_distribution<float> noise(0.0f, 0.05f);
    for (int i = 0; i < 500; ++i)
        profile.positions.emplace_back(0.1f * float(i), std::sin(0.02f * float(i)) + noise(rng),
                                       0.0f);
    profile.line_offsets = {0, std::uint32_t(profile.size())};
    EXPECT_FALSE(is_unorganized(profile));
    EXPECT_FALSE(is_unorganized(one_line_grid(40, 50))) << "rows in order walk as a line";

    // The same shuffled points are unorganized, unless they are in lines or on a sample grid.
    ScanCloud shuffled = one_line_grid(40, 50);
    std::shuffle(shuffled.positions.begin(), shuffled.positions.end(), rng);
    ASSERT_TRUE(is_unorganized(shuffled));
    ScanCloud lines = shuffled;
    lines.line_offsets = {0, 1000, 2000};
    EXPECT_FALSE(is_unorganized(lines)) << "the file says where its lines are";
    ScanCloud indexed = shuffled;
    indexed.sample_index = std::vector<std::uint32_t>(indexed.size(), 0);
    std::iota(indexed.sample_index.begin(), indexed.sample_index.end(), 0u);
    EXPECT_FALSE(is_unorganized(indexed));

    ScanCloud copies;
    copies.positions.assign(1000, Vec3f(1, 2, 3));
    copies.line_offsets = {0, std::uint32_t(copies.size())};
    EXPECT_FALSE(is_unorganized(copies)) << "one point copied: no order to get wrong";
    EXPECT_FALSE(is_unorganized(ScanCloud{}));
}

} // namespace
} // namespace colorsurf
