// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/io/io.h"
#include "colorsurf/io/stl.h"
#include "io/mesh_fixture.h"
#include "support/test_util.h"

#include <cstdlib>
#include <cstring>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

// STL re-indexes vertices: compare corner by corner, in world coordinates.
void expect_same_triangles(const io::Geometry& back, const io::Geometry& g, double tolerance)
{
    ASSERT_EQ(back.faces.size(), g.faces.size());
    for (std::size_t f = 0; f < g.faces.size(); ++f)
        for (int k = 0; k < 3; ++k)
            ASSERT_LE((back.points.world(back.faces[f][k]) - g.points.world(g.faces[f][k])).norm(),
                      tolerance)
                << "face " << f << " corner " << k;
}

class StlEncoding : public testing::TestWithParam<io::Encoding>
{
};

TEST_P(StlEncoding, RoundTripIsIndexedAndConnected)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh({.colors = false});
    io::write(g.points, g.faces, dir / "m.stl", {.encoding = GetParam()});
    const io::Geometry back = io::read(dir / "m.stl");
    EXPECT_EQ(back.points.size(), g.points.size()); // shared corners merged again
    expect_same_triangles(back, g, 0.0);
}

TEST_P(StlEncoding, SurveyOriginSurvives)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh({.origin = Vec3d(512345.0, 6123456.0, 300.0)});
    io::write(g.points, g.faces, dir / "s.stl", {.encoding = GetParam()});
    const io::Geometry back = io::read(dir / "s.stl");
    EXPECT_FALSE(back.points.origin.isZero());
    expect_same_triangles(back, g, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(All, StlEncoding,
                         testing::Values(io::Encoding::Default, io::Encoding::Ascii));

TEST(StlColors, FifteenBitFaceColorsAreAtMostFourOffPerChannel)
{
    test::TempDir dir;
    const io::Geometry g = test::color_ramp();
    io::write(g.points, g.faces, dir / "ramp.stl");
    EXPECT_THAT(test::read_file(dir / "ramp.stl").substr(0, 80), HasSubstr("VisCAM"));
    const io::Geometry back = io::read(dir / "ramp.stl");
    ASSERT_EQ(back.points.colors.size(), g.points.size());
    for (std::size_t f = 0; f < g.faces.size(); ++f)
        for (int k = 0; k < 3; ++k)
        {
            const Rgb8 a = g.points.colors[g.faces[f][k]];
            const Rgb8 b = back.points.colors[back.faces[f][k]];
            EXPECT_LE(std::abs(a.r - b.r), 4) << "face " << f;
            EXPECT_LE(std::abs(a.g - b.g), 4) << "face " << f;
            EXPECT_LE(std::abs(a.b - b.b), 4) << "face " << f;
        }
}

TEST(StlColors, AsciiStoresNoneAndSaysSo)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh();
    Diagnostics d;
    io::write(g.points, g.faces, dir / "a.stl", {.encoding = io::Encoding::Ascii}, &d);
    ASSERT_EQ(d.warning_count, 1u);
    EXPECT_THAT(d.warnings[0], HasSubstr("ascii stl stores no colors"));
    EXPECT_FALSE(io::read(dir / "a.stl").points.has_colors());
}

TEST(StlColors, UncoloredBinaryHasNoColors)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh({.colors = false});
    io::write(g.points, g.faces, dir / "plain.stl");
    EXPECT_FALSE(io::read(dir / "plain.stl").points.has_colors());
}

std::string binary_stl(std::string header, std::uint16_t attribute)
{
    header.resize(80, '\0');
    std::string s = header;
    const std::uint32_t n = 1;
    s.append(reinterpret_cast<const char*>(&n), 4);
    const float v[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0};
    s.append(reinterpret_cast<const char*>(v), sizeof v);
    s.append(reinterpret_cast<const char*>(&attribute), 2);
    return s;
}

TEST(ReadStl, BinaryWhoseHeaderStartsWithSolidIsBinary)
{
    const auto g = io::read_stl(binary_stl("solid but binary", 0x8000 | (31 << 10)), "b.stl");
    ASSERT_EQ(g.faces.size(), 1u);
    ASSERT_TRUE(g.points.has_colors());
    EXPECT_EQ(g.points.colors[0], (Rgb8{255, 0, 0})); // VisCAM: red in bits 10-14
}

TEST(ReadStl, MaterialiseColorsAreReversedAndUseTheObjectColor)
{
    std::string header = "COLOR=";
    header += std::string("\x10\x20\x30\xff", 4);
    EXPECT_EQ(io::read_stl(binary_stl(header, 31), "m.stl").points.colors[0], (Rgb8{255, 0, 0}));
    EXPECT_EQ(io::read_stl(binary_stl(header, 0x8000), "m.stl").points.colors[0],
              (Rgb8{0x10, 0x20, 0x30}));
}

TEST(ReadStl, AsciiMergesEqualCornersAndWarnsAboutDegenerateFacets)
{
    const std::string facet = " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n"
                              "   vertex 1 0 0\n   vertex 1 1 0\n  endloop\n endfacet\n";
    const std::string quad_half = " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n"
                                  "   vertex 1 1 0\n   vertex -0 1 0\n  endloop\n endfacet\n";
    const std::string needle = " facet normal 0 0 0\n  outer loop\n   vertex 0 0 0\n"
                               "   vertex 0 0 0\n   vertex 1 0 0\n  endloop\n endfacet\n";
    Diagnostics d;
    const auto g =
        io::read_stl("solid q\n" + facet + quad_half + needle + "endsolid q\n", "q.stl", {}, &d);
    EXPECT_EQ(g.points.size(), 4u); // -0 and 0 are one vertex
    ASSERT_EQ(g.faces.size(), 3u);
    EXPECT_EQ(g.faces[1], (Face{0, 2, 3}));
    ASSERT_EQ(d.warning_count, 1u);
    EXPECT_THAT(d.warnings[0], HasSubstr("q.stl:16: facet 2"));
}

TEST(WriteStl, FacetNormalsAreComputedUnitOrZero)
{
    test::TempDir dir;
    io::Geometry g;
    g.points.positions = {Vec3f(0, 0, 0), Vec3f(2, 0, 0), Vec3f(0, 2, 0), Vec3f(4, 0, 0)};
    g.points.end_line();
    g.faces = {{0, 1, 2}, {0, 1, 3}};
    io::write(g.points, g.faces, dir / "n.stl");
    const std::string bytes = test::read_file(dir / "n.stl");
    ASSERT_EQ(bytes.size(), 84u + 2 * 50u);
    float n[3];
    std::memcpy(n, bytes.data() + 84, sizeof n);
    EXPECT_EQ(Vec3f(n[0], n[1], n[2]), Vec3f(0, 0, 1));
    std::memcpy(n, bytes.data() + 134, sizeof n);
    EXPECT_EQ(Vec3f(n[0], n[1], n[2]), Vec3f(0, 0, 0));
}

TEST(WriteStl, PointsWithoutFacesAreReportedLost)
{
    test::TempDir dir;
    Diagnostics d;
    io::write_scan(test::grid_mesh().points, dir / "p.stl", {}, &d);
    ASSERT_GE(d.warning_count, 1u);
    EXPECT_THAT(d.warnings[0], HasSubstr("stores only triangles"));
}

struct BadStlFile
{
    const char* name;
    const char* where; // "name:line: " (ascii) or "name: triangle k" (binary)
    const char* says;
    std::size_t lenient_skips;
};

class ReadStlBadFile : public testing::TestWithParam<BadStlFile>
{
};

TEST_P(ReadStlBadFile, IsAnErrorNamingFileAndPlace)
{
    const BadStlFile bad = GetParam();
    EXPECT_THAT(
        [&] { (void)io::read(test::data_dir() / "bad" / bad.name); },
        ThrowsMessage<ParseError>(testing::AllOf(HasSubstr(bad.where), HasSubstr(bad.says))));
}

TEST_P(ReadStlBadFile, LenientReadingSkipsTheFacet)
{
    const BadStlFile bad = GetParam();
    Diagnostics d;
    if (bad.lenient_skips == 0) // structural: nothing to skip, lenient mode fails as well
    {
        EXPECT_THROW((void)io::read(test::data_dir() / "bad" / bad.name, {.lenient = true}, &d),
                     ParseError);
        return;
    }
    const auto g = io::read(test::data_dir() / "bad" / bad.name, {.lenient = true}, &d);
    EXPECT_EQ(d.skipped, bad.lenient_skips);
    EXPECT_FALSE(g.faces.empty());
}

INSTANTIATE_TEST_SUITE_P(
    FailureModes, ReadStlBadFile,
    testing::Values(
        BadStlFile{"stl_binary_truncated.stl", "stl_binary_truncated.stl: triangle 1: ",
                   "the file ends inside it (the header claims 3 triangles", 1},
        BadStlFile{"stl_binary_nan.stl",
                   "stl_binary_nan.stl: triangle 1: ", "expected finite vertex coordinates", 1},
        BadStlFile{"stl_binary_short.stl", "stl_binary_short.stl: ", "fewer than the 84", 0},
        // Found by fuzz_stl: float corners 6e38 apart have no float position relative to the
        // first (the global shift's origin); the second became inf.
        BadStlFile{"stl_binary_beyond_float.stl", "stl_binary_beyond_float.stl: triangle 1: ",
                   "a vertex beyond the float range", 1},
        BadStlFile{"stl_ascii_coordinate_beyond_float.stl",
                   "stl_ascii_coordinate_beyond_float.stl:9: ",
                   "facet 1: a vertex beyond the float range", 1},
        BadStlFile{"stl_ascii_bad_vertex.stl", "stl_ascii_bad_vertex.stl:12: ",
                   "facet 1: expected 'vertex x y z' with finite numbers", 1},
        BadStlFile{"stl_ascii_two_vertices.stl", "stl_ascii_two_vertices.stl:6: ",
                   "facet 0: expected 3 vertices before 'endloop', got 2", 1},
        BadStlFile{"stl_ascii_ends_inside_facet.stl",
                   "stl_ascii_ends_inside_facet.stl:11: ", "the file ends inside facet 1", 1},
        BadStlFile{"stl_ascii_unexpected_keyword.stl", "stl_ascii_unexpected_keyword.stl:9: ",
                   "expected 'facet normal nx ny nz' or 'endsolid', got ' vertex 0 0 0'", 1},
        BadStlFile{"stl_ascii_no_outer_loop.stl",
                   "stl_ascii_no_outer_loop.stl:3: ", "facet 0: expected 'outer loop'", 1}),
    [](const auto& param_info)
    {
        std::string n = param_info.param.name;
        return n.substr(0, n.find('.'));
    });

} // namespace
} // namespace colorsurf
