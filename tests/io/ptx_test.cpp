// SPDX-License-Identifier: MIT
// Tests of io/ptx.h: structure, transform, gaps, colors, errors and round trips (SPEC §1).
#include "colorsurf/core/error.h"
#include "colorsurf/io/ptx.h"
#include "support/test_util.h"

#include <Eigen/Geometry>
#include <bit>
#include <cmath>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <string>
#include <vector>

namespace colorsurf::io
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

std::string header(long long columns, long long rows,
                   const std::string& transform = "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n")
{
    return std::to_string(columns) + "\n" + std::to_string(rows) +
           "\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n" + transform;
}

ScanCloud read_ptx_text(const std::string& text, const ReadOptions& options = {},
                        Diagnostics* diagnostics = nullptr)
{
    return read_ptx(text, "mem.ptx", options, diagnostics);
}

ScanCloud round_trip(const ScanCloud& cloud, const ReadOptions& options = {})
{
    test::TempDir dir;
    const auto path = dir / "out.ptx";
    {
        AtomicWriter out(path);
        write_ptx(cloud, out);
        out.commit();
    }
    return read_ptx(test::read_file(path), path, options);
}

/// A colored scan of a wavy surface: `lines` columns, points at rows given by a stride pattern
/// so sample_index has gaps.
ScanCloud make_ptx_scan(int lines, int rows, const Vec3d& origin = Vec3d::Zero())
{
    ScanCloud cloud;
    cloud.origin = origin;
    for (int k = 0; k < lines; ++k)
    {
        for (int r = 0; r < rows; ++r)
        {
            if ((r + k) % 4 == 3)
                continue; // a gap
            const double u = 0.013 * r, v = 0.021 * k;
            cloud.positions.emplace_back(
                static_cast<float>(u), static_cast<float>(v),
                static_cast<float>(0.1 * std::sin(7 * u) * std::cos(5 * v)));
            cloud.colors.push_back({static_cast<std::uint8_t>(r * 37),
                                    static_cast<std::uint8_t>(k * 11),
                                    static_cast<std::uint8_t>(255 - r)});
            cloud.intensity.push_back(static_cast<float>(r) / static_cast<float>(rows));
            cloud.sample_index.push_back(static_cast<std::uint32_t>(r));
        }
        cloud.end_line();
    }
    return cloud;
}

TEST(ReadPtx, TwoScansWithTransformBecomeOneLinePerColumn)
{
    // Scan 2 is rotated 90 degrees about z and translated; row-vector convention puts the
    // translation in row 4.
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.block<3, 3>(0, 0) =
        Eigen::AngleAxisd(EIGEN_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix().transpose();
    m.block<1, 3>(3, 0) = Eigen::RowVector3d(10, 20, 30);
    std::string transform;
    for (int r = 0; r < 4; ++r)
    {
        for (int c = 0; c < 4; ++c)
            transform += std::to_string(m(r, c)) + (c < 3 ? " " : "\n");
    }
    const std::string text = header(2, 2) + "1 2 3 0.1\n1 2 4 0.2\n2 2 3 0.3\n2 2 4 0.4\n" +
                             header(1, 3, transform) + "1 0 0 0.5\n0 1 0 0.6\n1 1 1 0.7\n";
    const ScanCloud cloud = read_ptx_text(text);
    validate(cloud);
    ASSERT_EQ(cloud.line_count(), 3u);
    EXPECT_EQ(cloud.line_size(0), 2u);
    EXPECT_EQ(cloud.line_size(1), 2u);
    EXPECT_EQ(cloud.line_size(2), 3u);
    EXPECT_EQ(cloud.mode, ScanMode::Unknown);
    EXPECT_FALSE(cloud.has_colors());
    ASSERT_TRUE(cloud.has_intensity());
    EXPECT_FLOAT_EQ(cloud.intensity[5], 0.6f);
    // Scan 1 untouched.
    EXPECT_EQ(cloud.world(2), Vec3d(2, 2, 3));
    // Scan 2: world = [p 1] * M.
    for (int i = 0; i < 3; ++i)
    {
        const Eigen::RowVector4d p[3] = {{1, 0, 0, 1}, {0, 1, 0, 1}, {1, 1, 1, 1}};
        const Eigen::RowVector4d expected = p[i] * m;
        EXPECT_NEAR(
            (cloud.world(4 + static_cast<std::size_t>(i)) - expected.head<3>().transpose()).norm(),
            0, 1e-5)
            << "point " << i;
    }
    // The rotation really moved the point: x axis maps to y.
    EXPECT_NEAR(cloud.world(4).y(), 21, 1e-5);
}

TEST(ReadPtx, ZeroPointsAreGapsThatKeepRowIndices)
{
    const std::string text = header(2, 4) + "1 1 1 0.5\n0 0 0 0\n1 1 3 0.5\n0 0 0 0.5\n" +
                             "0 0 0 0\n2 1 2 0.5\n2 1 3 0.5\n2 1 4 0.5\n";
    const ScanCloud cloud = read_ptx_text(text);
    ASSERT_EQ(cloud.size(), 5u);
    ASSERT_EQ(cloud.line_count(), 2u);
    EXPECT_EQ(cloud.sample_index, (std::vector<std::uint32_t>{0, 2, 1, 2, 3}));
    EXPECT_EQ(cloud.world(1), Vec3d(1, 1, 3));
}

TEST(ReadPtx, ColorsAndIntensityAreKept)
{
    const std::string text =
        header(1, 3) + "1 2 3 0.25 10 20 30\n0 0 0 0.5 0 0 0\n4 5 6 0.75 255 0 7\n";
    const ScanCloud cloud = read_ptx_text(text);
    ASSERT_EQ(cloud.size(), 2u);
    ASSERT_TRUE(cloud.has_colors());
    EXPECT_EQ(cloud.colors[0], (Rgb8{10, 20, 30}));
    EXPECT_EQ(cloud.colors[1], (Rgb8{255, 0, 7}));
    EXPECT_EQ(cloud.intensity, (std::vector<float>{0.25f, 0.75f}));
    EXPECT_EQ(cloud.sample_index, (std::vector<std::uint32_t>{0, 2}));
}

TEST(ReadPtx, MissingSamplesWithoutColorsDoNotDecideAColoredScan)
{
    const std::string text = header(1, 3) + "0 0 0 0\n1 2 3 0.5 1 2 3\n0 0 0 0\n";
    const ScanCloud cloud = read_ptx_text(text);
    ASSERT_EQ(cloud.size(), 1u);
    EXPECT_TRUE(cloud.has_colors());
}

TEST(ReadPtx, EmptyInputIsAnEmptyCloudWithAWarning)
{
    for (const std::string text : {"", "\n\n  \n"})
    {
        Diagnostics diagnostics;
        const ScanCloud cloud = read_ptx_text(text, {}, &diagnostics);
        EXPECT_TRUE(cloud.empty());
        EXPECT_EQ(cloud.line_count(), 0u);
        ASSERT_EQ(diagnostics.warning_count, 1u);
        EXPECT_THAT(diagnostics.warnings[0], HasSubstr("empty"));
    }
}

TEST(ReadPtx, LenientSkipsAndCountsBadPointsButKeepsRows)
{
    const std::string text = header(1, 5) + "1 2 3 0.5\n1 2 oops 0.5\n1 2 5 0.5\n1 2\n1 2 7 0.5\n";
    EXPECT_THROW((void)read_ptx_text(text), ParseError);
    Diagnostics diagnostics;
    const ScanCloud cloud = read_ptx_text(text, {.lenient = true}, &diagnostics);
    EXPECT_EQ(cloud.size(), 3u);
    EXPECT_EQ(diagnostics.skipped, 2u);
    ASSERT_EQ(diagnostics.warnings.size(), 2u);
    EXPECT_THAT(diagnostics.warnings[0], HasSubstr("mem.ptx:12:"));
    EXPECT_THAT(diagnostics.warnings[1], HasSubstr("mem.ptx:14:"));
    EXPECT_EQ(cloud.sample_index, (std::vector<std::uint32_t>{0, 2, 4}));
}

TEST(ReadPtx, LenientStillFailsOnHeaderErrors)
{
    const std::string text = "4\nrows\n";
    EXPECT_THAT([&] { (void)read_ptx_text(text, {.lenient = true}); },
                ThrowsMessage<ParseError>(HasSubstr("mem.ptx:2: expected the row count")));
}

TEST(ReadPtx, HugeClaimedScanFailsAsTruncatedWithoutAllocating)
{
    const std::string text = header(4000000, 4000000) + "1 2 3 0.5\n";
    EXPECT_THAT(
        [&] { (void)read_ptx_text(text); },
        ThrowsMessage<ParseError>(HasSubstr("mem.ptx:12: scan 1 (header at line 1) is truncated: "
                                            "expected 16000000000000 points")));
}

TEST(ReadPtx, LenientKeepsThePointsOfATruncatedScan)
{
    const std::string text = header(3, 2) + "1 2 3 0.5\n1 2 4 0.5\n1 3 3 0.5\n";
    Diagnostics d;
    const ScanCloud c = read_ptx_text(text, {.lenient = true}, &d);
    EXPECT_EQ(c.size(), 3u);
    EXPECT_EQ(c.line_count(), 2u); // the whole column and the start of the next
    EXPECT_EQ(d.skipped, 1u);
}

TEST(ReadPtx, ASingularTransformIsAnErrorNotACollapsedScan)
{
    for (const char* transform :
         {"0 0 0 0\n0 0 0 0\n0 0 0 0\n0 0 0 1\n", "1 0 0 0\n2 0 0 0\n0 0 1 0\n5 5 5 1\n"})
        EXPECT_THAT([&] { (void)read_ptx_text(header(1, 1, transform) + "1 2 3 0.5\n"); },
                    ThrowsMessage<ParseError>(HasSubstr("the transform of scan 1 is singular")));
}

TEST(ReadPtx, ScanWithZeroRowsHasNoPointsHoweverManyColumns)
{
    const std::string text = header(4000000000, 0) + header(1, 1) + "1 2 3 0.5\n";
    const ScanCloud cloud = read_ptx_text(text);
    EXPECT_EQ(cloud.size(), 1u);
    EXPECT_EQ(cloud.line_count(), 1u);
}

TEST(ReadPtx, ReportsProgressAndHonoursCancel)
{
    std::string text = header(100, 1000);
    for (int i = 0; i < 100000; ++i)
        text += "1.2345678 2.3456789 3.4567891 0.5\n";
    std::size_t calls = 0, last_done = 0;
    Progress progress(
        [&](std::string_view stage, std::size_t done, std::size_t total)
        {
            EXPECT_EQ(stage, "read ptx");
            EXPECT_EQ(total, text.size());
            EXPECT_GE(done, last_done);
            last_done = done;
            ++calls;
        },
        Progress::Clock::duration::zero());
    (void)read_ptx_text(text, {.progress = &progress});
    EXPECT_GE(calls, 3u);
    EXPECT_EQ(last_done, text.size());
    last_done = 0;
    progress.cancel();
    EXPECT_THROW((void)read_ptx_text(text, {.progress = &progress}), Cancelled);
}

struct BadPtxFile
{
    const char* name;
    int line;
    const char* gist;
};

class ReadPtxBadFile : public testing::TestWithParam<BadPtxFile>
{
};

TEST_P(ReadPtxBadFile, NamesFileLineAndWhatWasExpected)
{
    const BadPtxFile bad = GetParam();
    const auto path = test::data_dir() / "bad" / bad.name;
    const std::string text = test::read_file(path);
    const std::string where = std::string(bad.name) + ":" + std::to_string(bad.line) + ": ";
    EXPECT_THAT([&] { (void)read_ptx(text, path); }, ThrowsMessage<ParseError>(HasSubstr(where)));
    EXPECT_THAT([&] { (void)read_ptx(text, path); },
                ThrowsMessage<ParseError>(HasSubstr(bad.gist)));
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, ReadPtxBadFile,
    testing::Values(
        BadPtxFile{"ptx_bad_column_count.ptx", 1,
                   "expected the column count of scan 1 (one whole number), got 'abc'"},
        BadPtxFile{"ptx_fractional_row_count.ptx", 2, "expected the row count of scan 1"},
        BadPtxFile{"ptx_short_scanner_position.ptx", 3,
                   "expected the scanner position of scan 1 (3 numbers)"},
        BadPtxFile{"ptx_bad_scanner_axis.ptx", 5,
                   "expected scanner axis 2 of scan 1 (3 numbers), got '0 x 0'"},
        BadPtxFile{"ptx_column_vector_transform.ptx", 7,
                   "ending in 0 (PTX transforms are row-vector style"},
        BadPtxFile{"ptx_header_cut_short.ptx", 9,
                   "expected transform row 3 of scan 1 (4 numbers), got the end"},
        BadPtxFile{"ptx_truncated_scan.ptx", 14,
                   "truncated: expected 4 points (2 columns x 2 rows), got 3"},
        BadPtxFile{"ptx_bad_point.ptx", 12, "expected 'x y z i', got '1 2 oops 0.5'"},
        BadPtxFile{"ptx_three_value_point.ptx", 12, "expected 'x y z i', got '1 2 3'"},
        BadPtxFile{"ptx_non_finite_point.ptx", 12, "expected finite numbers, got '1 nan 3 0.5'"},
        BadPtxFile{"ptx_color_out_of_range.ptx", 12, "expected colors 0..255"},
        BadPtxFile{"ptx_mixed_point_shapes.ptx", 12,
                   "expected 'x y z i r g b' like the rest of scan 1"},
        BadPtxFile{"ptx_scans_disagree_on_colors.ptx", 22, "all scans must agree on colors"}),
    test::fixture_name<testing::TestParamInfo<BadPtxFile>>);

TEST(ReadPtx, CheckedInSampleHasTwoScansAndGaps)
{
    const auto path = test::data_dir() / "good" / "two_scans.ptx";
    const std::string text = test::read_file(path);
    std::size_t missing = 0;
    for (std::size_t at = 0; (at = text.find("\n0 0 0 0.5 0 0 0\n", at)) != std::string::npos; ++at)
        ++missing;
    ASSERT_GT(missing, 0u);
    const ScanCloud cloud = read_ptx(text, path);
    validate(cloud);
    EXPECT_EQ(cloud.line_count(), 4u + 3u); // 4 columns, then 3
    EXPECT_EQ(cloud.size(), 4u * 6u + 3u * 5u - missing);
    EXPECT_TRUE(cloud.has_colors());
    // Scan 2 starts with (2, 0, 0); its transform maps x to y and translates by (10, 20, 1.5).
    const std::size_t first = cloud.line_offsets[4];
    EXPECT_EQ(cloud.sample_index[first], 0u);
    EXPECT_LT((cloud.world(first) - Vec3d(10, 22, 1.5)).norm(), 1e-6);
}

TEST(WritePtx, RoundTripKeepsLinesGapsColorsAndPositions)
{
    const ScanCloud cloud = make_ptx_scan(5, 13);
    const ScanCloud back = round_trip(cloud);
    validate(back);
    EXPECT_EQ(back.line_offsets, cloud.line_offsets);
    EXPECT_EQ(back.sample_index, cloud.sample_index);
    EXPECT_EQ(back.colors, cloud.colors);
    EXPECT_EQ(back.intensity, cloud.intensity);
    EXPECT_EQ(back.origin, cloud.origin);
    EXPECT_EQ(back.positions, cloud.positions);
}

TEST(WritePtx, LeftPacksLinesWithoutSampleIndexAndWritesDefaultIntensity)
{
    ScanCloud cloud;
    for (int k = 0; k < 3; ++k)
    {
        for (int i = 0; i <= k; ++i)
            cloud.positions.emplace_back(0.5f * static_cast<float>(i), static_cast<float>(k),
                                         0.25f);
        cloud.end_line();
    }
    // A real point at the origin must not turn into a missing sample.
    cloud.positions.emplace_back(0.0f, 0.0f, 0.0f);
    cloud.end_line();
    const ScanCloud back = round_trip(cloud);
    EXPECT_EQ(back.line_offsets, cloud.line_offsets);
    EXPECT_EQ(back.positions, cloud.positions);
    EXPECT_EQ(back.sample_index, (std::vector<std::uint32_t>{0, 0, 1, 0, 1, 2, 0}));
    ASSERT_EQ(back.intensity.size(), cloud.size());
    for (float v : back.intensity)
        EXPECT_EQ(v, 0.5f);
}

TEST(WritePtx, FloatsWhoseShortestTextMisroundsThroughDoubleStayExact)
{
    // 7.038531e-26 is the shortest text of this float, but read as a double and rounded to
    // float it gives the neighbouring float; the writer must notice.
    const float tricky = std::bit_cast<float>(0x15ae43fdu);
    ScanCloud cloud;
    cloud.positions = {{tricky, -tricky, 1.0f}, {1.5f, tricky, 2.0f}};
    cloud.end_line();
    const ScanCloud back = round_trip(cloud);
    EXPECT_EQ(back.positions, cloud.positions);
}

TEST(WritePtx, WritesHeaderAndMissingSamplesAsLeicaDoes)
{
    ScanCloud cloud;
    cloud.positions = {{1, 2, 3}};
    cloud.colors = {{4, 5, 6}};
    cloud.sample_index = {2};
    cloud.end_line();
    test::TempDir dir;
    {
        AtomicWriter out(dir / "one.ptx");
        write_ptx(cloud, out);
        out.commit();
    }
    const std::string text = test::read_file(dir / "one.ptx");
    EXPECT_EQ(text, header(1, 3) + "0 0 0 0 0 0 0\n0 0 0 0 0 0 0\n1 2 3 0.5 4 5 6\n");
}

TEST(WritePtx, LargeCoordinatesKeepTenthOfAMillimetre)
{
    const Vec3d origin(1.0e6, 2.0e6, 350.0);
    const ScanCloud cloud = make_ptx_scan(4, 9, origin);
    const ScanCloud back = round_trip(cloud);
    ASSERT_EQ(back.size(), cloud.size());
    EXPECT_NE(back.origin, Vec3d::Zero());
    double worst = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
        worst = std::max(worst, (back.world(i) - cloud.world(i)).cwiseAbs().maxCoeff());
    EXPECT_LT(worst, 1e-4);
    // Without the shift the same file loses precision in float: the test above is not vacuous.
    const ScanCloud flat = round_trip(cloud, {.shift_large_coordinates = false});
    double flat_worst = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
        flat_worst = std::max(flat_worst, (flat.world(i) - cloud.world(i)).cwiseAbs().maxCoeff());
    EXPECT_GT(flat_worst, 1e-3);
}

TEST(WritePtx, RejectsSampleIndexThatDoesNotIncrease)
{
    ScanCloud cloud;
    cloud.positions = {{1, 2, 3}, {1, 2, 4}};
    cloud.sample_index = {3, 3};
    cloud.end_line();
    test::TempDir dir;
    AtomicWriter out(dir / "x.ptx");
    EXPECT_THAT([&] { write_ptx(cloud, out); },
                ThrowsMessage<InvalidInput>(HasSubstr("sample_index must increase")));
}

} // namespace
} // namespace colorsurf::io
