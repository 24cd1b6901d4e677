// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/io/io.h"
#include "colorsurf/io/off.h"
#include "io/mesh_fixture.h"
#include "support/test_util.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;
using testing::StartsWith;
using testing::ThrowsMessage;

TEST(OffRoundTrip, KeepsPositionsColorsNormalsAndFacesExactly)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh({.normals = true});
    io::write(g.points, g.faces, dir / "m.off");
    EXPECT_THAT(test::read_file(dir / "m.off"), StartsWith("CNOFF\n"));
    const io::Geometry back = io::read(dir / "m.off");
    EXPECT_EQ(back.points.positions, g.points.positions);
    EXPECT_EQ(back.points.colors, g.points.colors);
    EXPECT_EQ(back.points.normals, g.points.normals);
    EXPECT_EQ(back.faces, g.faces);
}

TEST(OffRoundTrip, EveryEightBitColorAndPlainOff)
{
    test::TempDir dir;
    const io::Geometry ramp = test::color_ramp();
    io::write(ramp.points, ramp.faces, dir / "ramp.off");
    EXPECT_THAT(test::read_file(dir / "ramp.off"), StartsWith("COFF\n"));
    EXPECT_EQ(io::read(dir / "ramp.off").points.colors, ramp.points.colors);

    const io::Geometry plain = test::grid_mesh({.colors = false});
    io::write(plain.points, plain.faces, dir / "plain.off");
    EXPECT_THAT(test::read_file(dir / "plain.off"), StartsWith("OFF\n"));
    const io::Geometry back = io::read(dir / "plain.off");
    EXPECT_FALSE(back.points.has_colors());
    test::expect_same_mesh(back, plain, 0.0);
}

TEST(OffRoundTrip, SurveyOriginSurvives)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh({.origin = Vec3d(512345.25, 6123456.5, 300)});
    io::write(g.points, g.faces, dir / "s.off");
    const io::Geometry back = io::read(dir / "s.off");
    EXPECT_FALSE(back.points.origin.isZero());
    test::expect_same_mesh(back, g, 1e-6);
}

TEST(ReadOff, ForeignLayoutsAreUnderstood)
{
    // Counts on the keyword line, comments, float colors with alpha, a quad with a face color.
    const std::string text =
        "COFF 4 1 0 # counts here\n# a comment\n"
        "0 0 0 1 0 0 1\n1 0 0 0 1.0 0 1\n\n1 1 0 0 0 1 1\n0 1 0 0.5 0.5 0.5 1\n"
        "4 0 1 2 3 255 0 0\n";
    const auto g = io::read_off(text, "f.off");
    ASSERT_EQ(g.points.size(), 4u);
    EXPECT_EQ(g.points.colors[0], (Rgb8{255, 0, 0}));
    EXPECT_EQ(g.points.colors[3], (Rgb8{128, 128, 128}));
    ASSERT_EQ(g.faces.size(), 2u);
    EXPECT_EQ(g.faces[1], (Face{0, 2, 3}));

    // Plain OFF whose vertices carry three integer colors.
    const auto h =
        io::read_off("OFF\n3 1 0\n0 0 0 10 20 30\n1 0 0 1 1 1\n0 1 0 0 0 0\n3 0 1 2\n", "i.off");
    ASSERT_TRUE(h.points.has_colors());
    EXPECT_EQ(h.points.colors[0], (Rgb8{10, 20, 30}));
    EXPECT_EQ(h.points.colors[1], (Rgb8{1, 1, 1}));
}

TEST(ReadOff, DegenerateFacesAreKeptWithAWarning)
{
    Diagnostics d;
    const auto g = io::read_off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 0 2\n", "d.off", {}, &d);
    EXPECT_EQ(g.faces.size(), 1u);
    ASSERT_EQ(d.warning_count, 1u);
    EXPECT_THAT(d.warnings[0], HasSubstr("d.off:6: face 0"));
}

struct BadOffFile
{
    const char* name;
    std::size_t line;
    const char* says;
    std::size_t lenient_skips; // 0: structural, fails in lenient mode too
};

class ReadOffBadFile : public testing::TestWithParam<BadOffFile>
{
};

TEST_P(ReadOffBadFile, IsAnErrorNamingFileAndLine)
{
    const BadOffFile bad = GetParam();
    const std::string where = std::string(bad.name) + ":" + std::to_string(bad.line) + ": ";
    EXPECT_THAT([&] { (void)io::read(test::data_dir() / "bad" / bad.name); },
                ThrowsMessage<ParseError>(testing::AllOf(HasSubstr(where), HasSubstr(bad.says))));
}

TEST_P(ReadOffBadFile, LenientReadingSkipsRecordsButNotStructure)
{
    const BadOffFile bad = GetParam();
    const auto path = test::data_dir() / "bad" / bad.name;
    if (bad.lenient_skips == 0)
    {
        EXPECT_THROW((void)io::read(path, {.lenient = true}), ParseError);
        return;
    }
    Diagnostics d;
    const auto g = io::read(path, {.lenient = true}, &d);
    EXPECT_EQ(d.skipped, bad.lenient_skips);
    EXPECT_NO_THROW(validate(g.points));
}

INSTANTIATE_TEST_SUITE_P(
    FailureModes, ReadOffBadFile,
    testing::Values(
        BadOffFile{"off_bad_keyword.off", 1, "expected OFF, COFF, NOFF or CNOFF", 0},
        BadOffFile{"off_bad_counts.off", 2, "expected 'vertices faces edges' counts", 0},
        BadOffFile{"off_huge_count.off", 2, "counts 99999999999 1 exceed", 0},
        BadOffFile{"off_vertices_truncated.off", 6, "expected 4 vertices, the file ends after 3",
                   0},
        BadOffFile{"off_faces_truncated.off", 6, "expected 2 faces, the file ends after 1", 0},
        BadOffFile{"off_face_index_out_of_range.off", 7,
                   "face 1: vertex index 7 is out of range (3 vertices)", 1},
        BadOffFile{"off_not_a_number.off", 4, "vertex 1: expected a number, got 'oops'", 2},
        BadOffFile{"off_coordinate_beyond_float.off", 4, "vertex 1: expected finite coordinates",
                   2},
        BadOffFile{"off_color_out_of_range.off", 4, "vertex 1: expected colors in 0..255 or 0..1",
                   2},
        BadOffFile{"off_column_count_changes.off", 4, "expected 7 numbers as on line 3, got 6", 2},
        BadOffFile{"off_face_too_short.off", 7, "face 1: expected 'n i0 ... i(n-1)'", 1}),
    [](const auto& param_info)
    {
        std::string n = param_info.param.name;
        return n.substr(0, n.find('.'));
    });

} // namespace
} // namespace colorsurf
