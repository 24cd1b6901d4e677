// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/io/io.h"
#include "colorsurf/io/vrml.h"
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

TEST(VrmlRoundTrip, KeepsPositionsColorsNormalsAndFacesExactly)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh({.normals = true});
    io::write(g.points, g.faces, dir / "m.wrl");
    const std::string text = test::read_file(dir / "m.wrl");
    EXPECT_THAT(text, StartsWith("#VRML V2.0 utf8\n"));
    EXPECT_THAT(text, HasSubstr("colorPerVertex TRUE"));
    Diagnostics d;
    const io::Geometry back = io::read(dir / "m.wrl", {}, &d);
    EXPECT_EQ(d.warning_count, 0u);
    EXPECT_EQ(back.points.positions, g.points.positions);
    EXPECT_EQ(back.points.colors, g.points.colors);
    EXPECT_EQ(back.points.normals, g.points.normals);
    EXPECT_EQ(back.faces, g.faces);
}

TEST(VrmlRoundTrip, EveryEightBitColorComesBackExactly)
{
    test::TempDir dir;
    const io::Geometry g = test::color_ramp();
    io::write(g.points, g.faces, dir / "ramp.wrl");
    EXPECT_EQ(io::read(dir / "ramp.wrl").points.colors, g.points.colors);
}

TEST(VrmlRoundTrip, PointsBecomeAPointSet)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh();
    io::write_scan(g.points, dir / "p.wrl");
    EXPECT_THAT(test::read_file(dir / "p.wrl"), HasSubstr("PointSet"));
    const io::Geometry back = io::read(dir / "p.wrl");
    EXPECT_TRUE(back.faces.empty());
    EXPECT_EQ(back.points.positions, g.points.positions);
    EXPECT_EQ(back.points.colors, g.points.colors);
}

TEST(VrmlRoundTrip, SurveyOriginSurvives)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh({.origin = Vec3d(512345.25, 6123456.5, 300)});
    io::write(g.points, g.faces, dir / "s.wrl");
    const io::Geometry back = io::read(dir / "s.wrl");
    EXPECT_FALSE(back.points.origin.isZero());
    test::expect_same_mesh(back, g, 1e-6);
}

// Count of non-overlapping occurrences of `what` in `text`.
std::size_t occurrences(const std::string& text, const std::string& what)
{
    std::size_t n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
        ++n;
    return n;
}

TEST(WriteVrml, MeshesGetAMatteDiffuseMaterialSoViewersLightThem)
{
    // Without a Material, VRML97 turns lighting off: meshes are drawn as flat silhouettes.
    test::TempDir dir;
    for (const bool colors : {true, false})
    {
        SCOPED_TRACE(colors ? "colored" : "colorless");
        io::Geometry g = test::grid_mesh();
        if (!colors)
            g.points.colors.clear();
        io::write(g.points, g.faces, dir / "m.wrl");
        const std::string text = test::read_file(dir / "m.wrl");
        EXPECT_EQ(occurrences(text, "Shape {"), 1u);
        EXPECT_EQ(occurrences(text, "appearance Appearance {"), 1u);
        EXPECT_THAT(text, HasSubstr("material Material {\n      diffuseColor 0.8 0.8 0.8\n"
                                    "      specularColor 0 0 0\n      ambientIntensity 0.2\n"));
        EXPECT_LT(text.find("appearance"), text.find("geometry IndexedFaceSet"));
        EXPECT_THAT(text, testing::Not(HasSubstr("emissiveColor")));
        Diagnostics d;
        const io::Geometry back = io::read(dir / "m.wrl", {}, &d);
        EXPECT_EQ(d.warning_count, 0u);
        EXPECT_EQ(back.points.positions, g.points.positions);
        EXPECT_EQ(back.points.colors, g.points.colors);
        EXPECT_EQ(back.faces, g.faces);
    }
}

TEST(WriteVrml, PointSetsGetAnEmissiveMaterialSoColorlessCloudsAreNotBlack)
{
    // VRML97 never lights a PointSet; without colors it is drawn in the emissiveColor (default
    // black).
    test::TempDir dir;
    io::Geometry g = test::grid_mesh();
    g.points.colors.clear();
    io::write_scan(g.points, dir / "p.wrl");
    const std::string text = test::read_file(dir / "p.wrl");
    EXPECT_THAT(text, HasSubstr("material Material {\n      emissiveColor 0.8 0.8 0.8\n"));
    EXPECT_LT(text.find("appearance"), text.find("geometry PointSet"));
    EXPECT_THAT(text, testing::Not(HasSubstr("diffuseColor")));
    const io::Geometry back = io::read(dir / "p.wrl");
    EXPECT_EQ(back.points.positions, g.points.positions);
    EXPECT_FALSE(back.points.has_colors());
}

TEST(ReadVrml, HandWrittenScenesAreUnderstood)
{
    const std::string text = R"(#VRML V2.0 utf8
# a comment
PROTO Thing [ field SFFloat size 1 ] { Group { } }
WorldInfo { title "a {tricky} [title]" info [ "x", "y" ] }
DEF Top Transform {
  translation 1 2 3   rotation 0 1 0 1.57
  children [
    Shape {
      appearance Appearance { material Material { diffuseColor 1 0 0 } }
      geometry DEF Mesh IndexedFaceSet {
        coordIndex [ 0 1 2 3 -1 ]  # a quad, fanned
        coord DEF C Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0 ] }
        color Color { color [ 1 0 0, 0 0 1 ] }
        colorPerVertex FALSE
        colorIndex [ 1 ]
        solid FALSE
      }
    }
    Shape { geometry PointSet { coord Coordinate { point 5 5 5 } } }
    Thing { size 2 }
  ]
}
ROUTE Top.translation TO Top.translation
)";
    Diagnostics d;
    const auto g = io::read_vrml(text, "hand.wrl", {}, &d);
    EXPECT_EQ(d.warning_count, 0u);
    ASSERT_EQ(g.points.size(), 5u);
    ASSERT_EQ(g.faces.size(), 2u);
    EXPECT_EQ(g.faces[1], (Face{0, 2, 3}));
    ASSERT_TRUE(g.points.has_colors());
    EXPECT_EQ(g.points.colors[0], (Rgb8{0, 0, 255}));     // the face's color
    EXPECT_EQ(g.points.colors[4], (Rgb8{255, 255, 255})); // the PointSet has none
    EXPECT_EQ(g.points.positions[4], Vec3f(5, 5, 5));
}

TEST(ReadVrml, ForeignAppearancesAreIgnored)
{
    // Textures, texture coordinates, shared (DEF / USE) appearances and every Material field.
    const std::string text = R"(#VRML V2.0 utf8
Shape {
  appearance DEF Look Appearance {
    material Material { ambientIntensity 0.3 diffuseColor 1 0.5 0 emissiveColor 0 0 0
                        shininess 0.9 specularColor 1 1 1 transparency 0.25 }
    texture ImageTexture { url [ "skin.png" "http://example.com/skin.jpg" ] repeatS FALSE }
    textureTransform TextureTransform { scale 2 2 rotation 0.5 center 0.5 0.5 }
  }
  geometry IndexedFaceSet {
    coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0 ] }
    texCoord TextureCoordinate { point [ 0 0, 1 0, 1 1 ] }
    texCoordIndex [ 0 1 2 -1 ]
    coordIndex [ 0 1 2 -1 ]
    creaseAngle 0.5 ccw TRUE convex TRUE
  }
}
Shape { appearance USE Look geometry IndexedFaceSet {
  coord Coordinate { point [ 0 0 1, 1 0 1, 1 1 1 ] } coordIndex [ 0 1 2 -1 ] } }
Shape { appearance Appearance { material NULL } geometry PointSet {
  coord Coordinate { point [ 5 5 5 ] } } }
)";
    Diagnostics d;
    const auto g = io::read_vrml(text, "looks.wrl", {}, &d);
    EXPECT_EQ(d.warning_count, 0u);
    ASSERT_EQ(g.points.size(), 7u);
    ASSERT_EQ(g.faces.size(), 2u);
    EXPECT_EQ(g.faces[1], (Face{3, 4, 5}));
    EXPECT_FALSE(g.points.has_colors()); // a Material's color is no vertex color
}

TEST(ReadVrml, ColorIndexPerVertexAndDegenerateFaces)
{
    const std::string text = "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {\n"
                             " coord Coordinate { point [ 0 0 0 1 0 0 0 1 0 ] }\n"
                             " color Color { color [ 0 1 0 1 1 1 ] }\n"
                             " coordIndex [ 0 1 2 -1 0 0 1 ]\n colorIndex [ 1 0 1 -1 1 1 1 ] } }\n";
    Diagnostics d;
    const auto g = io::read_vrml(text, "ci.wrl", {}, &d);
    ASSERT_EQ(g.faces.size(), 2u);
    EXPECT_EQ(g.points.colors[0], (Rgb8{255, 255, 255}));
    EXPECT_EQ(g.points.colors[1], (Rgb8{0, 255, 0}));
    ASSERT_EQ(d.warning_count, 1u);
    EXPECT_THAT(d.warnings[0], HasSubstr("1 degenerate face(s)"));
}

struct BadVrmlFile
{
    const char* name;
    std::size_t line;
    const char* says;
    std::size_t lenient_skips; // 0: a syntax error, fatal in lenient mode too
};

class ReadVrmlBadFile : public testing::TestWithParam<BadVrmlFile>
{
};

TEST_P(ReadVrmlBadFile, IsAnErrorNamingFileAndLine)
{
    const BadVrmlFile bad = GetParam();
    const std::string where = std::string(bad.name) + ":" + std::to_string(bad.line) + ": ";
    EXPECT_THAT([&] { (void)io::read(test::data_dir() / "bad" / bad.name); },
                ThrowsMessage<ParseError>(testing::AllOf(HasSubstr(where), HasSubstr(bad.says))));
}

TEST_P(ReadVrmlBadFile, LenientReadingSkipsBadFacesButNotSyntaxErrors)
{
    const BadVrmlFile bad = GetParam();
    const auto path = test::data_dir() / "bad" / bad.name;
    if (bad.lenient_skips == 0)
    {
        EXPECT_THROW((void)io::read(path, {.lenient = true}), ParseError);
        return;
    }
    Diagnostics d;
    const auto g = io::read(path, {.lenient = true}, &d);
    EXPECT_EQ(d.skipped, bad.lenient_skips);
    EXPECT_FALSE(g.faces.empty());
}

INSTANTIATE_TEST_SUITE_P(
    FailureModes, ReadVrmlBadFile,
    testing::Values(
        BadVrmlFile{"wrl_bad_header.wrl", 1, "VRML 1.0 is not supported", 0},
        BadVrmlFile{"wrl_no_header.wrl", 1, "expected the VRML97 header", 0},
        BadVrmlFile{"wrl_index_out_of_range.wrl", 5,
                    "coordIndex[6]: vertex index 3 is out of range (3 points)", 1},
        BadVrmlFile{"wrl_not_a_number.wrl", 5, "expected a number in point, got 'one'", 0},
        BadVrmlFile{"wrl_coordinate_beyond_float.wrl", 4, "Coordinate point 3: expected finite", 2},
        BadVrmlFile{"wrl_point_not_triples.wrl", 4, "Coordinate: expected x y z triples, got 8", 0},
        BadVrmlFile{"wrl_unclosed_bracket.wrl", 4, "point: '[' not closed", 0},
        BadVrmlFile{"wrl_missing_open_brace.wrl", 4, "expected '{' after 'IndexedFaceSet'", 0},
        BadVrmlFile{"wrl_color_count.wrl", 5, "Color: 2 colors for 3 points", 0},
        BadVrmlFile{"wrl_unclosed_string.wrl", 3, "string not closed", 0}),
    [](const auto& param_info)
    {
        std::string n = param_info.param.name;
        return n.substr(0, n.find('.'));
    });

} // namespace
} // namespace colorsurf
