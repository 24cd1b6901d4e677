// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/pipeline.h"

#include <gtest/gtest.h>

namespace colorsurf
{
namespace
{

TEST(Summarize, CountsLinesLengthsSpacingAndColors)
{
    ScanCloud c;
    // Line 0: 3 points 1 apart (length 2); line 1: 2 points 3 apart (length 3).
    c.positions = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(2, 0, 0), Vec3f(0, 1, 0), Vec3f(3, 1, 0)};
    c.line_offsets = {0, 3, 5};
    c.colors = {{0, 0, 0}, {255, 0, 0}, {255, 0, 0}, {0, 0, 10}, {0, 0, 10}};
    const auto s = pipeline::summarize(c);
    EXPECT_EQ(s.points, 5u);
    EXPECT_EQ(s.lines, 2u);
    EXPECT_EQ(s.min_line_points, 2u);
    EXPECT_EQ(s.max_line_points, 3u);
    EXPECT_DOUBLE_EQ(s.min_line_length, 2.0);
    EXPECT_DOUBLE_EQ(s.max_line_length, 3.0);
    EXPECT_DOUBLE_EQ(s.median_spacing, 1.0);
    EXPECT_EQ(s.distinct_colors, 3u);
    EXPECT_DOUBLE_EQ(s.mean_color[0], 102.0);
    EXPECT_EQ(s.max_color[2], 10);
    const auto j = pipeline::to_json(s);
    EXPECT_EQ(j["points"], 5);
    EXPECT_EQ(j["colors"], true);
    EXPECT_EQ(j["bbox"]["max"][0], 3.0);
}

TEST(Summarize, EmptyCloudHasNoBox)
{
    const auto j = pipeline::to_json(pipeline::summarize(ScanCloud{}));
    EXPECT_EQ(j["points"], 0);
    EXPECT_EQ(j["lines"], 0);
    EXPECT_TRUE(j["bbox"].is_null());
}

TEST(Report, JsonCarriesTheContractKeysOfFirstAndLastStep)
{
    pipeline::Report r;
    r.steps.push_back({.name = "a", .input_points = 10, .output_points = 8, .ms = 1.5});
    r.steps.push_back(
        {.name = "b", .input_points = 8, .output_points = 4, .output_faces = 6, .ms = 2});
    const auto j = pipeline::to_json(r);
    EXPECT_EQ(j["input_points"], 10);
    EXPECT_EQ(j["output_points"], 4);
    EXPECT_EQ(j["output_faces"], 6);
    EXPECT_DOUBLE_EQ(j["ms"].get<double>(), 3.5);
    EXPECT_EQ(j["steps"].size(), 2u);
}

TEST(Timed, ReturnsTheResultAndANonNegativeTime)
{
    auto [value, ms] = pipeline::timed([] { return 42; });
    EXPECT_EQ(value, 42);
    EXPECT_GE(ms, 0.0);
}

} // namespace
} // namespace colorsurf
