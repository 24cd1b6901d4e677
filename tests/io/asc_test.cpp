// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/io/asc.h"
#include "colorsurf/io/io.h"
#include "support/test_util.h"

#include <cmath>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <random>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

// A scan with lines of different lengths (a one-point line among them), colors and odd values.
ScanCloud make_lines_cloud(std::uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-100.0f, 100.0f);
    std::uniform_int_distribution<int> c(0, 255);
    ScanCloud cloud;
    for (int length : {5, 1, 17, 2, 40})
    {
        for (int i = 0; i < length; ++i)
        {
            cloud.positions.emplace_back(u(rng), u(rng), u(rng));
            cloud.colors.push_back({static_cast<std::uint8_t>(c(rng)),
                                    static_cast<std::uint8_t>(c(rng)),
                                    static_cast<std::uint8_t>(c(rng))});
        }
        cloud.end_line();
    }
    cloud.positions[3] = Vec3f(1e-7f, -0.1f, 3.4028e38f); // tiny, inexact and huge values
    return cloud;
}

TEST(AscDelimiters, ASemicolonLineHasDecimalCommas)
{
    // A European CSV: semicolons separate fields, commas are decimal commas (issue 11: this was
    // read as the point (1, 5, 2) with color (5, 3, 5)).
    Diagnostics d;
    const ScanCloud c = io::read_asc("x;y;z\n1,5;2,5;3,5\n-0,25; 4 ;1e1\n", "e.csv", {}, &d);
    ASSERT_EQ(c.size(), 2u);
    EXPECT_FALSE(c.has_colors());
    EXPECT_EQ(c.world(0), Vec3d(1.5, 2.5, 3.5));
    EXPECT_EQ(c.world(1), Vec3d(-0.25, 4, 10));
    // Without semicolons a comma separates, as in any CSV.
    const ScanCloud plain = io::read_asc("1.5,2.5,3.5\n", "p.csv", {}, nullptr);
    EXPECT_EQ(plain.world(0), Vec3d(1.5, 2.5, 3.5));
}

TEST(ReadAsc, RoundTripKeepsPointsLinesAndColorsExactly)
{
    test::TempDir dir;
    const ScanCloud cloud = make_lines_cloud(7);
    io::write_scan(cloud, dir / "scan.asc");
    const ScanCloud back = io::read_scan(dir / "scan.asc");
    ASSERT_EQ(back.size(), cloud.size());
    EXPECT_EQ(back.line_offsets, cloud.line_offsets);
    EXPECT_EQ(back.colors, cloud.colors);
    EXPECT_EQ(back.positions, cloud.positions);
}

TEST(ReadAsc, XyzAndCsvRoundTripPointsAndColorsAsOneLine)
{
    test::TempDir dir;
    const ScanCloud cloud = make_lines_cloud(8);
    for (const char* name : {"scan.xyz", "scan.csv", "scan.txt"})
    {
        io::write_scan(cloud, dir / name);
        const ScanCloud back = io::read_scan(dir / name);
        EXPECT_EQ(back.positions, cloud.positions) << name;
        EXPECT_EQ(back.colors, cloud.colors) << name;
        EXPECT_EQ(back.line_count(), 1u) << name;
    }
    EXPECT_THAT(test::read_file(dir / "scan.csv"), testing::StartsWith("x,y,z,r,g,b\n"));
}

TEST(ReadAsc, IntensityColumnRoundTrips)
{
    test::TempDir dir;
    ScanCloud cloud = make_lines_cloud(9);
    for (std::size_t i = 0; i < cloud.size(); ++i)
        cloud.intensity.push_back(float(i) / 7.0f);
    io::write_scan(cloud, dir / "scan.asc");
    const ScanCloud back = io::read_scan(dir / "scan.asc");
    EXPECT_EQ(back.intensity, cloud.intensity);
    EXPECT_EQ(back.colors, cloud.colors);
    EXPECT_EQ(back.line_offsets, cloud.line_offsets);
}

TEST(ReadAsc, UnitColorsAreDecidedOncePerFile)
{
    // 0..1 floats: scaled by 255.
    auto unit = io::read_asc("0 0 0 0.5 1 0\n1 0 0 0 0.25 1\n", "unit.asc");
    ASSERT_EQ(unit.colors.size(), 2u);
    EXPECT_EQ(unit.colors[0], (Rgb8{128, 255, 0}));
    EXPECT_EQ(unit.colors[1], (Rgb8{0, 64, 255}));
    // Integers 0 and 1 only: 0..255 scale (nothing says they are fractions).
    auto ints = io::read_asc("0 0 0 1 0 1\n", "ints.asc");
    EXPECT_EQ(ints.colors[0], (Rgb8{1, 0, 1}));
    // A fraction in a file with values above 1 is 0..255 (rounded).
    auto mixed = io::read_asc("0 0 0 0.4 200 3\n", "mixed.asc");
    EXPECT_EQ(mixed.colors[0], (Rgb8{0, 200, 3}));
}

TEST(ReadAsc, SendscanVariantsEndLines)
{
    const auto cloud = io::read_asc(
        "1 0 0\nSendscan1\n2 0 0\n3 0 0\nSendscan 2\n4 0 0\nSENDSCAN3\n  sendscan4\n5,0,0\n",
        "lines.asc");
    EXPECT_EQ(cloud.line_offsets, (std::vector<std::uint32_t>{0, 1, 3, 4, 5}));
}

TEST(ReadAsc, SeparatorsCommentsAndBlankLines)
{
    const auto cloud =
        io::read_asc("# header comment\n\n1,2,3\n\t4\t5\t6\n 7 , 8 ; 9 \r\n\n", "seps.asc");
    ASSERT_EQ(cloud.size(), 3u);
    EXPECT_EQ(cloud.positions[1], Vec3f(4, 5, 6));
    EXPECT_EQ(cloud.positions[2], Vec3f(7, 8, 9));
}

TEST(ReadAsc, DataAfterEndCloudIsIgnoredWithAWarning)
{
    Diagnostics d;
    const auto cloud =
        io::read_asc("1 2 3\nSendscan1\n**end cloud**\n4 5 6\ngarbage\n", "end.asc", {}, &d);
    EXPECT_EQ(cloud.size(), 1u);
    ASSERT_EQ(d.warnings.size(), 1u);
    EXPECT_THAT(d.warnings[0], HasSubstr("2 non-blank line(s) after **end cloud** ignored"));
}

TEST(ReadAsc, EmptyFileAndCommentsOnlyGiveNoPointsAndAWarning)
{
    for (const char* text : {"", "# only\n# comments\n\n"})
    {
        Diagnostics d;
        const auto cloud = io::read_asc(text, "empty.asc", {}, &d);
        EXPECT_TRUE(cloud.empty());
        EXPECT_EQ(cloud.line_count(), 0u);
        ASSERT_EQ(d.warning_count, 1u);
        EXPECT_THAT(d.warnings[0], HasSubstr("holds no points"));
    }
}

TEST(ReadAsc, OnePointLinesAreKept)
{
    const auto cloud =
        io::read_asc("1 1 1\nSendscan1\n2 2 2\nSendscan2\n3 3 3\nSendscan3\n", "one.asc");
    EXPECT_EQ(cloud.line_count(), 3u);
    for (std::size_t k = 0; k < 3; ++k)
        EXPECT_EQ(cloud.line_size(k), 1u);
}

TEST(ReadAsc, CsvHeaderRowIsSkipped)
{
    const auto cloud = io::read_asc("x,y,z,r,g,b\n1,2,3,10,20,30\n", "h.csv");
    ASSERT_EQ(cloud.size(), 1u);
    EXPECT_EQ(cloud.colors[0], (Rgb8{10, 20, 30}));
}

struct BadAscFile
{
    const char* name;
    std::size_t line;
    const char* says;
};

class ReadAscBadFile : public testing::TestWithParam<BadAscFile>
{
};

TEST_P(ReadAscBadFile, IsAnErrorNamingFileAndLine)
{
    const BadAscFile bad = GetParam();
    const auto path = test::data_dir() / "bad" / bad.name;
    const std::string where = std::string(bad.name) + ":" + std::to_string(bad.line) + ": ";
    EXPECT_THAT([&] { (void)io::read_scan(path); },
                ThrowsMessage<ParseError>(testing::AllOf(HasSubstr(where), HasSubstr(bad.says))));
}

TEST_P(ReadAscBadFile, LenientReadingSkipsAndCountsTheLine)
{
    const auto path = test::data_dir() / "bad" / GetParam().name;
    Diagnostics d;
    const auto cloud = io::read_scan(path, {.lenient = true}, &d);
    EXPECT_EQ(d.skipped, 1u);
    EXPECT_NO_THROW(validate(cloud));
}

INSTANTIATE_TEST_SUITE_P(
    FailureModes, ReadAscBadFile,
    testing::Values(BadAscFile{"asc_not_a_number.asc", 3, "expected a number, got 'oops'"},
                    BadAscFile{"asc_too_few_numbers.asc", 2, "got 2 numbers"},
                    BadAscFile{"asc_too_many_numbers.asc", 1, "got more than 7 numbers"},
                    BadAscFile{"asc_column_count_changes.asc", 2,
                               "expected 6 numbers as on line 1"},
                    BadAscFile{"asc_color_out_of_range.asc", 3, "expected colors in 0..255"},
                    BadAscFile{"asc_negative_color.asc", 1, "expected colors in 0..255"},
                    BadAscFile{"asc_nan_coordinate.asc", 2, "expected finite coordinates"},
                    BadAscFile{"asc_inf_coordinate.asc", 2, "expected finite coordinates"},
                    // 4e62 is a finite double but no float: the cloud must not get an inf.
                    BadAscFile{"asc_coordinate_beyond_float.asc", 2, "within the float range"},
                    BadAscFile{"asc_bad_sendscan.asc", 2, "expected 'Sendscan<N>'"}),
    [](const auto& param_info)
    {
        std::string n = param_info.param.name;
        return n.substr(0, n.find('.'));
    });

// Issue 27: a coordinate so small that float would hold it as 0 (1e-46) was read as 0 without a
// word, while one beyond float's largest was refused: one rule both ways. A subnormal float
// (1e-40) holds its value and is kept.
TEST(ReadAsc, Issue27_ACoordinateBelowFloatsRangeIsRefusedLikeOneBeyondIt)
{
    test::TempDir dir;
    test::write_file(dir / "tiny.asc", "0 0 0\n1 2 1e-46\n3 4 5\n");
    EXPECT_THAT([&] { (void)io::read_scan(dir / "tiny.asc"); },
                ThrowsMessage<ParseError>(HasSubstr(
                    "tiny.asc:2: expected finite coordinates (within the float range), got "
                    "'1 2 1e-46'")));
    Diagnostics d;
    const ScanCloud lenient = io::read_scan(dir / "tiny.asc", {.lenient = true}, &d);
    EXPECT_EQ(lenient.size(), 2u);
    EXPECT_EQ(d.skipped, 1u);
    test::write_file(dir / "subnormal.asc", "0 0 0\n1 2 1e-40\n-0 0 0\n");
    const ScanCloud kept = io::read_scan(dir / "subnormal.asc");
    ASSERT_EQ(kept.size(), 3u);
    EXPECT_EQ(kept.positions[1].z(), 1e-40f);
}

TEST(ReadAsc, SurveyCoordinatesKeepATenthOfAMillimetre)
{
    // UTM-like coordinates in metres: 0.1 mm steps must survive reading and writing.
    test::TempDir dir;
    std::string text;
    for (int i = 0; i < 100; ++i)
        text += "512345." + std::to_string(1000 + i) + " 6123456.7891 " + std::to_string(300 + i) +
                ".0001\n";
    test::write_file(dir / "survey.asc", text);
    const ScanCloud cloud = io::read_scan(dir / "survey.asc");
    EXPECT_GT(cloud.origin.norm(), 1e6);
    for (int i = 0; i < 100; ++i)
    {
        const Vec3d w = cloud.world(static_cast<std::size_t>(i));
        EXPECT_NEAR(w.x(), 512345.1 + i * 1e-4, 2e-5);
        EXPECT_NEAR(w.y(), 6123456.7891, 2e-5);
        EXPECT_NEAR(w.z(), 300.0001 + i, 2e-5);
    }
    io::write_scan(cloud, dir / "again.asc");
    const ScanCloud back = io::read_scan(dir / "again.asc");
    EXPECT_EQ(back.positions, cloud.positions);
    EXPECT_EQ(back.origin, cloud.origin);
}

} // namespace
} // namespace colorsurf
