// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/io/io.h"
#include "colorsurf/io/obj.h"
#include "io/mesh_fixture.h"
#include "support/test_util.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

TEST(ObjRoundTrip, KeepsPositionsColorsNormalsAndFacesExactly)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh({.normals = true});
    io::write(g.points, g.faces, dir / "m.obj");
    Diagnostics d;
    const io::Geometry back = io::read(dir / "m.obj", {}, &d);
    EXPECT_EQ(back.points.positions, g.points.positions);
    EXPECT_EQ(back.points.colors, g.points.colors);
    EXPECT_EQ(back.points.normals, g.points.normals);
    EXPECT_EQ(back.faces, g.faces);
    EXPECT_EQ(d.warning_count, 0u);
}

TEST(ObjRoundTrip, EveryEightBitColorValueComesBackExactly)
{
    test::TempDir dir;
    const io::Geometry g = test::color_ramp();
    io::write(g.points, g.faces, dir / "ramp.obj");
    EXPECT_EQ(io::read(dir / "ramp.obj").points.colors, g.points.colors);
}

TEST(ObjRoundTrip, SaturatedColorsStayZeroToOne)
{
    // Only 0 and 1 in the file: 0..1 colors (pure red), not near-black 0..255 ones.
    const auto g = io::read_obj("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 1 1 1\nf 1 2 3\n", "s.obj");
    ASSERT_EQ(g.points.colors.size(), 3u);
    EXPECT_EQ(g.points.colors[0], (Rgb8{255, 0, 0}));
    EXPECT_EQ(g.points.colors[2], (Rgb8{255, 255, 255}));
}

TEST(ObjRoundTrip, SurveyOriginSurvives)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh({.origin = Vec3d(512345.25, 6123456.5, 300)});
    io::write(g.points, g.faces, dir / "survey.obj");
    const io::Geometry back = io::read(dir / "survey.obj");
    EXPECT_FALSE(back.points.origin.isZero());
    test::expect_same_mesh(back, g, 1e-6);
}

TEST(ObjRoundTrip, PointsWithoutFacesKeepTheirNormals)
{
    test::TempDir dir;
    io::Geometry g = test::grid_mesh({.normals = true});
    io::write_scan(g.points, dir / "p.obj");
    const io::Geometry back = io::read(dir / "p.obj");
    EXPECT_TRUE(back.faces.empty());
    EXPECT_EQ(back.points.normals, g.points.normals);
}

TEST(ReadObj, ForeignSyntaxIsUnderstoodSilently)
{
    const std::string text = "# made elsewhere\nmtllib a.mtl\no thing\ng group\ns 1\n"
                             "v 0 0 0 255 0 0\nv 1 0 0 0 255 0\nv 1 1 0 0 0 255\nv 0 1 0 9 9 9\n"
                             "vt 0 0\nvt 1 0\nvn 0 0 1\nusemtl red\n"
                             "f 1/1/1 2/2/1 3/1/1 4/2/1\nf -4//1 -2//1 -1//1\nl 1 2\n";
    Diagnostics d;
    const auto g = io::read_obj(text, "foreign.obj", {}, &d);
    EXPECT_EQ(d.warning_count, 0u);
    ASSERT_EQ(g.points.size(), 4u);
    EXPECT_EQ(g.points.colors[0], (Rgb8{255, 0, 0}));
    EXPECT_EQ(g.points.colors[3], (Rgb8{9, 9, 9})); // a value above 1: 0..255
    ASSERT_EQ(g.faces.size(), 3u);
    EXPECT_EQ(g.faces[0], (Face{0, 1, 2}));
    EXPECT_EQ(g.faces[1], (Face{0, 2, 3}));
    EXPECT_EQ(g.faces[2], (Face{0, 2, 3}));
    ASSERT_EQ(g.points.normals.size(), 4u);
    EXPECT_EQ(g.points.normals[1], Vec3f(0, 0, 1));
}

TEST(ReadObj, UnknownKeywordsAndDegenerateFacesAreWarnedOnce)
{
    Diagnostics d;
    const auto g = io::read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nfoo 1\nbar 2\nf 1 1 2\nf 1 2 3\n",
                                "w.obj", {}, &d);
    EXPECT_EQ(g.faces.size(), 2u);
    ASSERT_EQ(d.warning_count, 2u);
    EXPECT_THAT(d.warnings[0],
                HasSubstr("2 line(s) with an unknown keyword ignored; first: w.obj:4"));
    EXPECT_THAT(d.warnings[1], HasSubstr("1 degenerate face(s)"));
    EXPECT_THAT(d.warnings[1], HasSubstr("w.obj:6: face"));
}

TEST(ReadObj, LenientSkipsABadVertexAndTheFacesUsingIt)
{
    Diagnostics d;
    const auto g = io::read_obj("v 0 0 0\nv 1 nan 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 1 3 4\n", "l.obj",
                                {.lenient = true}, &d);
    EXPECT_EQ(d.skipped, 2u);
    ASSERT_EQ(g.points.size(), 3u);
    ASSERT_EQ(g.faces.size(), 1u);
    EXPECT_EQ(g.faces[0], (Face{0, 1, 2})); // file vertices 1 3 4 are stored 0 1 2
}

struct BadObjFile
{
    const char* name;
    std::size_t line;
    const char* says;
};

class ReadObjBadFile : public testing::TestWithParam<BadObjFile>
{
};

TEST_P(ReadObjBadFile, IsAnErrorNamingFileAndLine)
{
    const BadObjFile bad = GetParam();
    const std::string where = std::string(bad.name) + ":" + std::to_string(bad.line) + ": ";
    EXPECT_THAT([&] { (void)io::read(test::data_dir() / "bad" / bad.name); },
                ThrowsMessage<ParseError>(testing::AllOf(HasSubstr(where), HasSubstr(bad.says))));
}

TEST_P(ReadObjBadFile, LenientReadingSkipsAndCountsTheRecord)
{
    Diagnostics d;
    const auto g = io::read(test::data_dir() / "bad" / GetParam().name, {.lenient = true}, &d);
    EXPECT_EQ(d.skipped, 1u);
    EXPECT_NO_THROW(validate(g.points));
}

INSTANTIATE_TEST_SUITE_P(
    FailureModes, ReadObjBadFile,
    testing::Values(
        BadObjFile{"obj_not_a_number.obj", 2, "expected 'v x y z' or 'v x y z r g b', got"},
        BadObjFile{"obj_nan_vertex.obj", 2, "expected finite coordinates"},
        BadObjFile{"obj_coordinate_beyond_float.obj", 2, "within the float range"},
        BadObjFile{"obj_color_out_of_range.obj", 2, "expected colors in 0..1 or 0..255"},
        BadObjFile{"obj_face_index_out_of_range.obj", 4,
                   "vertex index 4 is out of range (3 vertices)"},
        BadObjFile{"obj_zero_index.obj", 4, "non-zero indices, got '0'"},
        BadObjFile{"obj_too_few_corners.obj", 4, "expected at least 3 vertices, got 2"},
        BadObjFile{"obj_bad_normal_index.obj", 5, "normal index 5 is out of range (1 normals)"},
        BadObjFile{"obj_bad_corner.obj", 4, "got '2/x'"}),
    [](const auto& param_info)
    {
        std::string n = param_info.param.name;
        return n.substr(0, n.find('.'));
    });

} // namespace
} // namespace colorsurf
