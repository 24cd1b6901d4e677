// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/io/io.h"
#include "colorsurf/io/ply.h"
#include "support/test_util.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <random>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

io::Geometry make_geometry()
{
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    io::Geometry g;
    ScanCloud& c = g.points;
    for (int line = 0; line < 6; ++line)
    {
        for (int i = 0; i < 10 + line; ++i)
        {
            c.positions.emplace_back(u(rng), u(rng), u(rng));
            c.colors.push_back({static_cast<std::uint8_t>(line * 40), static_cast<std::uint8_t>(i),
                                static_cast<std::uint8_t>(255 - i)});
            c.normals.push_back(Vec3f(u(rng), u(rng), 1.0f).normalized());
            c.intensity.push_back(u(rng));
            c.sample_index.push_back(static_cast<std::uint32_t>(2 * i));
        }
        c.end_line();
    }
    c.mode = ScanMode::Rotating;
    for (std::uint32_t i = 0; i + 2 < c.size(); i += 3)
        g.faces.push_back({i, i + 1, i + 2});
    return g;
}

void expect_same(const io::Geometry& a, const io::Geometry& b)
{
    EXPECT_EQ(a.points.positions, b.points.positions);
    EXPECT_EQ(a.points.colors, b.points.colors);
    EXPECT_EQ(a.points.normals, b.points.normals);
    EXPECT_EQ(a.points.intensity, b.points.intensity);
    EXPECT_EQ(a.points.sample_index, b.points.sample_index);
    EXPECT_EQ(a.points.line_offsets, b.points.line_offsets);
    EXPECT_EQ(a.points.mode, b.points.mode);
    EXPECT_EQ(a.faces, b.faces);
}

class PlyEncoding : public testing::TestWithParam<io::Encoding>
{
};

TEST_P(PlyEncoding, RoundTripKeepsEveryChannelLinesAndFaces)
{
    test::TempDir dir;
    const io::Geometry g = make_geometry();
    io::write(g.points, g.faces, dir / "m.ply", {.encoding = GetParam()});
    expect_same(io::read(dir / "m.ply"), g);
}

INSTANTIATE_TEST_SUITE_P(All, PlyEncoding,
                         testing::Values(io::Encoding::Ascii, io::Encoding::BinaryLittleEndian,
                                         io::Encoding::BinaryBigEndian));

TEST(ReadPly, ForeignLayoutsAreUnderstood)
{
    // double coordinates, ushort colors, a quad (fanned), an extra element, vertex_index name.
    const std::string text =
        "ply\nformat ascii 1.0\ncomment made elsewhere\nelement vertex 4\n"
        "property double x\nproperty double y\nproperty double z\n"
        "property ushort red\nproperty ushort green\nproperty ushort blue\nproperty float quality\n"
        "element face 1\nproperty list uchar int vertex_index\n"
        "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
        "0 0 0 65535 0 0 1\n1 0 0 0 65535 0 1\n1 1 0 0 0 65535 1\n0 1 0 257 257 257 1\n"
        "4 0 1 2 3\n0 1\n";
    const auto g = io::read_ply(text, "foreign.ply");
    ASSERT_EQ(g.points.size(), 4u);
    EXPECT_EQ(g.points.colors[0], (Rgb8{255, 0, 0}));
    EXPECT_EQ(g.points.colors[3], (Rgb8{1, 1, 1}));
    ASSERT_EQ(g.faces.size(), 2u);
    EXPECT_EQ(g.faces[0], (Face{0, 1, 2}));
    EXPECT_EQ(g.faces[1], (Face{0, 2, 3}));
    EXPECT_EQ(g.points.line_count(), 1u);
}

TEST(ReadPly, FloatColorsAreZeroToOne)
{
    const std::string text = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                             "property float y\nproperty float z\nproperty float red\n"
                             "property float green\nproperty float blue\nend_header\n"
                             "0 0 0 1 0.5 0\n";
    EXPECT_EQ(io::read_ply(text, "f.ply").points.colors[0], (Rgb8{255, 128, 0}));
}

TEST(ReadPly, SurveyCoordinatesRoundTripThroughDoubles)
{
    test::TempDir dir;
    ScanCloud c;
    c.origin = Vec3d(512345, 6123456, 300);
    c.positions = {Vec3f(0.1234f, 0.5678f, 0.0001f), Vec3f(-0.0001f, 0, 0)};
    c.end_line();
    io::write_scan(c, dir / "s.ply");
    EXPECT_THAT(test::read_file(dir / "s.ply"), HasSubstr("property double x"));
    const auto back = io::read_scan(dir / "s.ply");
    for (std::size_t i = 0; i < c.size(); ++i)
        EXPECT_NEAR((back.world(i) - c.world(i)).norm(), 0.0, 1e-9);
}

struct BadFile
{
    const char* name;
    const char* where; // "name:line: " or "name: " for binary data
    const char* says;
};

class ReadPlyBadFile : public testing::TestWithParam<BadFile>
{
};

TEST_P(ReadPlyBadFile, IsAnErrorNamingFileAndPlace)
{
    const BadFile bad = GetParam();
    EXPECT_THAT(
        [&] { (void)io::read(test::data_dir() / "bad" / bad.name); },
        ThrowsMessage<ParseError>(testing::AllOf(HasSubstr(bad.where), HasSubstr(bad.says))));
}

INSTANTIATE_TEST_SUITE_P(
    FailureModes, ReadPlyBadFile,
    testing::Values(
        BadFile{"ply_bad_magic.ply", "ply_bad_magic.ply:1: ", "expected the PLY magic"},
        BadFile{"ply_no_format.ply", "ply_no_format.ply:2: ", "expected a 'format' line"},
        BadFile{"ply_unknown_type.ply", "ply_unknown_type.ply:4: ", "unknown type 'float128'"},
        BadFile{"ply_missing_z.ply", "ply_missing_z.ply:3: ", "element vertex has no property z"},
        BadFile{"ply_ascii_truncated.ply", "ply_ascii_truncated.ply:", "expected 2 vertex records"},
        BadFile{"ply_face_index_out_of_range.ply",
                "ply_face_index_out_of_range.ply:12: ", "vertex index 7 is out of range"},
        // Found by fuzz_ply: an index beyond any integer type must be reported, not converted.
        BadFile{"ply_face_index_huge.ply", "ply_face_index_huge.ply:16: ", "is out of range"},
        // Found by fuzz_ply: two vertex elements with different layouts overflowed the reader.
        BadFile{"ply_vertex_declared_twice.ply", "ply_vertex_declared_twice.ply:7: ",
                "element vertex is declared twice (first on line 3)"},
        BadFile{"ply_ascii_not_a_number.ply",
                "ply_ascii_not_a_number.ply:8: ", "expected a number in vertex 0, got 'zero'"},
        BadFile{"ply_binary_truncated.ply",
                "ply_binary_truncated.ply: ", "binary data ends inside vertex"},
        BadFile{"ply_huge_count.ply", "ply_huge_count.ply:3: ", "claims 99999999999 records"},
        BadFile{"ply_nan_vertex.ply", "ply_nan_vertex.ply:8: ", "expected finite coordinates"},
        // Found by fuzz_ply: 4e62 is a finite double but no float; the cloud got an inf.
        BadFile{"ply_coordinate_beyond_float.ply", "ply_coordinate_beyond_float.ply:9: ",
                "vertex 1: expected finite coordinates (within the float range)"},
        BadFile{"ply_no_end_header.ply", "ply_no_end_header.ply:", "expected 'end_header'"}),
    [](const auto& param_info)
    {
        std::string n = param_info.param.name;
        return n.substr(0, n.find('.'));
    });

TEST(ReadPly, LenientSkipsBadFacesButNeverVerticesOfAMesh)
{
    Diagnostics d;
    const auto g = io::read(test::data_dir() / "bad" / "ply_face_index_out_of_range.ply",
                            {.lenient = true}, &d);
    EXPECT_EQ(g.faces.size(), 0u);
    EXPECT_EQ(d.skipped, 1u);
    EXPECT_EQ(g.points.size(), 2u);
}

} // namespace
} // namespace colorsurf
