// SPDX-License-Identifier: MIT
// Tests of fit/patches.h (issue 26): no patch spans a depth jump between lines or a line break,
// dropouts are bridged, and short lines make a patch of their own.
#include "colorsurf/fit/patches.h"

#include <gtest/gtest.h>
#include <set>

namespace colorsurf
{
namespace
{

// An organized grid, rows x cols, spacing 1, a plane at depth z(row, col).
template <class Depth>
ScanCloud grid(std::uint32_t rows, std::uint32_t cols, Depth z)
{
    ScanCloud c;
    for (std::uint32_t r = 0; r < rows; ++r)
    {
        for (std::uint32_t k = 0; k < cols; ++k)
            if (const double d = z(r, k); d > 0.0)
            {
                c.positions.emplace_back(float(k), float(r), float(d));
                c.sample_index.push_back(k);
            }
        c.end_line();
    }
    return c;
}

// The rows of the points of a patch.
std::set<int> rows_of(const ScanCloud& c, const fit::ScanPatch& p)
{
    std::set<int> rows;
    for (const auto& [b, e] : p.runs)
        for (std::uint32_t i = b; i < e; ++i)
            rows.insert(int(c.positions[i].y()));
    return rows;
}

TEST(ScanPatches, ADepthJumpBetweenLinesSplitsThePatch)
{
    // Rows 0..9 on a plane at depth 10, rows 10..19 at depth 40 (a step of 30 spacings).
    const ScanCloud c = grid(20, 30, [](auto r, auto) { return r < 10 ? 10.0 : 40.0; });
    const fit::ScanPatches p = fit::scan_patches(c, 4, 4);
    ASSERT_EQ(p.patches.size(), 2u);
    for (const fit::ScanPatch& patch : p.patches)
    {
        const std::set<int> rows = rows_of(c, patch);
        EXPECT_TRUE(*rows.rbegin() < 10 || *rows.begin() >= 10) << "a patch spans the jump";
        EXPECT_EQ(patch.runs.size(), 10u);
    }
    EXPECT_EQ(p.skipped_points, 0u);
}

TEST(ScanPatches, DropoutsAreBridgedAndAGapAlongLinesSplits)
{
    // A hole of 3 samples in row 5 is bridged; a gap of 20 missing columns in every row (a
    // doorway) makes two patches side by side.
    const ScanCloud c = grid(12, 60,
                             [](auto r, auto k)
                             {
                                 if (r == 5 && k >= 10 && k < 13)
                                     return -1.0;
                                 return k >= 25 && k < 45 ? -1.0 : 10.0;
                             });
    const fit::ScanPatches p = fit::scan_patches(c, 4, 4);
    ASSERT_EQ(p.patches.size(), 2u);
    for (const fit::ScanPatch& patch : p.patches)
        EXPECT_EQ(patch.runs.size(), 12u) << "the dropout split no row";
}

TEST(ScanPatches, ShortLinesMakeAPatchOfTheirOwn)
{
    // A laser scan (no sample indices): 20 lines of 100 points, then 10 lines of 15 points
    // (an ear, a fifth as long) continuing the surface; a fit of every line together dropped
    // them as stray lines.
    ScanCloud c;
    for (int l = 0; l < 30; ++l)
    {
        const int n = l < 20 ? 100 : 15;
        for (int k = 0; k < n; ++k)
            c.positions.emplace_back(float(k), float(l), 0.0f);
        c.end_line();
    }
    const fit::ScanPatches p = fit::scan_patches(c, 4, 4);
    ASSERT_EQ(p.patches.size(), 2u);
    EXPECT_EQ(p.patches[0].runs.size(), 20u);
    EXPECT_EQ(p.patches[1].runs.size(), 10u);
    EXPECT_EQ(p.skipped_points, 0u);
}

} // namespace
} // namespace colorsurf
