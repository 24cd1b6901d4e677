// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/core/scan_cloud.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <type_traits>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

ScanCloud three_lines()
{
    ScanCloud c;
    for (int line = 0; line < 3; ++line)
    {
        for (int i = 0; i < 4; ++i)
        {
            c.positions.emplace_back(float(i), float(line), 0.0f);
            c.colors.push_back({static_cast<std::uint8_t>(line), static_cast<std::uint8_t>(i), 0});
            c.intensity.push_back(float(line * 10 + i));
            c.normals.emplace_back(0.0f, 0.0f, 1.0f);
            c.sample_index.push_back(static_cast<std::uint32_t>(i));
        }
        c.end_line();
    }
    return c;
}

TEST(SelectPoints, KeepsEveryChannelInStepWithItsPoint)
{
    const ScanCloud c = three_lines();
    Keep keep(c.size(), 1);
    keep[1] = keep[6] = keep[11] = 0;
    SelectStats stats;
    const ScanCloud out = select_points(c, keep, &stats);
    EXPECT_NO_THROW(validate(out));
    EXPECT_EQ(out.size(), 9u);
    EXPECT_EQ(stats.removed_points, 3u);
    EXPECT_EQ(stats.removed_lines, 0u);
    EXPECT_EQ(out.line_offsets, (std::vector<std::uint32_t>{0, 3, 6, 9}));
    for (std::size_t i = 0; i < out.size(); ++i)
    {
        // Each channel was built from the same (line, i) pair: they must still agree.
        EXPECT_EQ(out.colors[i].r, out.positions[i].y());
        EXPECT_EQ(out.colors[i].g, out.positions[i].x());
        EXPECT_EQ(out.intensity[i], out.positions[i].y() * 10 + out.positions[i].x());
        EXPECT_EQ(out.sample_index[i], static_cast<std::uint32_t>(out.positions[i].x()));
    }
}

TEST(SelectPoints, EmptiedLinesVanishAndAreCounted)
{
    const ScanCloud c = three_lines();
    Keep keep(c.size(), 1);
    for (int i = 4; i < 8; ++i)
        keep[static_cast<std::size_t>(i)] = 0;
    SelectStats stats;
    const ScanCloud out = select_points(c, keep, &stats);
    EXPECT_EQ(out.line_count(), 2u);
    EXPECT_EQ(stats.removed_lines, 1u);
    EXPECT_EQ(out.positions[4].y(), 2.0f);
}

// A selection (what to delete) is no keep-mask: passing one where the other is expected, or
// plain flags where either is, does not compile.
static_assert(!std::is_convertible_v<Selection, Keep>);
static_assert(!std::is_convertible_v<Keep, Selection>);
static_assert(!std::is_convertible_v<Mask, Keep>);
static_assert(!std::is_convertible_v<Mask, Selection>);

TEST(Selection, OutsideKeepsWhatIsNotSelectedAndInsideWhatIs)
{
    Selection selected(6, 0);
    selected[1] = selected[4] = 1;
    const Keep out = outside(selected);
    const Keep in = inside(selected);
    for (std::size_t i = 0; i < 6; ++i)
    {
        EXPECT_EQ(out[i] != 0, selected[i] == 0) << i;
        EXPECT_EQ(in[i] != 0, selected[i] != 0) << i;
    }
    EXPECT_EQ(out.count() + in.count(), selected.size());
}

TEST(SelectPoints, RejectsAMaskOfTheWrongSize)
{
    EXPECT_THAT([] { (void)select_points(three_lines(), Keep(5, 1)); },
                ThrowsMessage<InvalidInput>(HasSubstr("mask has 5 flags for 12 points")));
}

TEST(Validate, NamesTheBrokenInvariant)
{
    ScanCloud c = three_lines();
    c.colors.pop_back();
    EXPECT_THAT([&] { validate(c); }, ThrowsMessage<InvalidInput>(HasSubstr("ScanCloud.colors")));
    c = three_lines();
    c.line_offsets.back() = 99;
    EXPECT_THAT([&] { validate(c); }, ThrowsMessage<InvalidInput>(HasSubstr("line_offsets")));
    c = three_lines();
    c.positions[5].x() = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THAT([&] { validate(c); }, ThrowsMessage<InvalidInput>(HasSubstr("positions[5]")));
}

TEST(EndLine, NeverRecordsAnEmptyLine)
{
    ScanCloud c;
    c.end_line();
    c.positions.emplace_back(0.0f, 0.0f, 0.0f);
    c.end_line();
    c.end_line();
    EXPECT_EQ(c.line_count(), 1u);
}

TEST(BoundingBox, AddsTheGlobalShift)
{
    ScanCloud c = three_lines();
    c.origin = Vec3d(1e6, 2e6, 0);
    const BBox box = bounding_box(c);
    EXPECT_EQ(box.min, Vec3d(1e6, 2e6, 0));
    EXPECT_EQ(box.max, Vec3d(1e6 + 3, 2e6 + 2, 0));
}

} // namespace
} // namespace colorsurf
