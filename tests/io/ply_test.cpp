// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/io/io.h"
#include "colorsurf/io/ply.h"
#include "support/test_util.h"

#include <algorithm>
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
            c.line_break.push_back(i > 0 && i % 4 == 0 ? 1 : 0);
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
    EXPECT_EQ(a.points.line_break, b.points.line_break);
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

TEST_P(PlyEncoding, LineBreaksAreAUcharVertexPropertyOnlyWhenTheCloudHasThem)
{
    test::TempDir dir;
    io::Geometry g = make_geometry();
    ASSERT_TRUE(g.points.has_line_breaks());
    io::write(g.points, g.faces, dir / "b.ply", {.encoding = GetParam()});
    EXPECT_THAT(test::read_file(dir / "b.ply"), HasSubstr("property uchar line_break\n"));
    const io::Geometry back = io::read(dir / "b.ply");
    EXPECT_EQ(back.points.line_break, g.points.line_break);
    EXPECT_GT(std::count(back.points.line_break.begin(), back.points.line_break.end(), 1), 0);

    g.points.line_break.clear();
    io::write(g.points, g.faces, dir / "n.ply", {.encoding = GetParam()});
    EXPECT_THAT(test::read_file(dir / "n.ply"), testing::Not(HasSubstr("line_break")));
    EXPECT_FALSE(io::read(dir / "n.ply").points.has_line_breaks());
}

INSTANTIATE_TEST_SUITE_P(All, PlyEncoding,
                         testing::Values(io::Encoding::Ascii, io::Encoding::BinaryLittleEndian,
                                         io::Encoding::BinaryBigEndian));

TEST(PlyHostile, AnUnknownScanModeCommentIsAWarningAtItsLine)
{
    const std::string text = "ply\nformat ascii 1.0\ncomment colorsurf scan_mode sideways\n"
                             "element vertex 1\nproperty float x\nproperty float y\n"
                             "property float z\nend_header\n1 2 3\n";
    Diagnostics d;
    const io::Geometry g = io::read_ply(text, "m.ply", {}, &d);
    EXPECT_EQ(g.points.size(), 1u);
    EXPECT_EQ(g.points.mode, ScanMode::Unknown);
    ASSERT_EQ(d.warnings.size(), 1u);
    EXPECT_THAT(d.warnings[0], HasSubstr("m.ply:3: scan mode must be"));
}

TEST(PlyHostile, ANegativeListLengthIsNamedAsSuch)
{
    std::string data = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
                       "property float x\nproperty float y\nproperty float z\n"
                       "element face 1\nproperty list char int vertex_indices\nend_header\n";
    const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    data.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
    data.push_back(static_cast<char>(-3));
    data.append(12, '\0');
    EXPECT_THAT([&] { (void)io::read_ply(data, "n.ply", {}, nullptr); },
                ThrowsMessage<ParseError>(
                    HasSubstr("face 0: the list 'vertex_indices' has a negative length (-3)")));
}

// Issue 27: a PLY of doubles whose coordinate float would hold as 0 (1e-300) was read as 0
// without a word, while one beyond float's largest was refused: one rule both ways.
TEST(ReadPly, Issue27_ADoubleCoordinateBelowFloatsRangeIsRefusedLikeOneBeyondIt)
{
    std::string data = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
                       "property double x\nproperty double y\nproperty double z\nend_header\n";
    const double xyz[9] = {0, 0, 0, 1, 1e-300, 0, 2, 0, 1e-40};
    data.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
    EXPECT_THAT([&] { (void)io::read_ply(data, "tiny.ply", {}, nullptr); },
                ThrowsMessage<ParseError>(HasSubstr(
                    "tiny.ply: vertex 1: expected finite coordinates (within the float range)")));
    Diagnostics d;
    const io::Geometry g = io::read_ply(data, "tiny.ply", {.lenient = true}, &d);
    ASSERT_EQ(g.points.size(), 2u);
    EXPECT_EQ(d.skipped, 1u);
    EXPECT_EQ(g.points.positions[1].z(), 1e-40f); // subnormal: float holds it
}

TEST(ReadPly, LineBreakOfAnyTypeIsNonZeroMeansBreak)
{
    for (const char* type : {"int", "float", "char"})
    {
        SCOPED_TRACE(type);
        const std::string text = std::string("ply\nformat ascii 1.0\nelement vertex 4\n"
                                             "property float x\nproperty float y\n"
                                             "property float z\nproperty ") +
                                 type +
                                 " line_break\nend_header\n0 0 0 0\n1 0 0 2\n2 0 0 -1\n3 0 0 0\n";
        EXPECT_EQ(io::read_ply(text, "b.ply").points.line_break,
                  (std::vector<std::uint8_t>{0, 1, 1, 0}));
    }
    // The binary fast path (fixed-size records) reads it too.
    std::string binary = "ply\nformat binary_little_endian 1.0\nelement vertex 2\n"
                         "property float x\nproperty float y\nproperty float z\n"
                         "property short line_break\nend_header\n";
    for (const auto& [x, b] : {std::pair<float, std::int16_t>{1, 0}, {2, 7}})
    {
        for (float v : {x, 0.0f, 0.0f})
            binary.append(reinterpret_cast<const char*>(&v), sizeof v);
        binary.append(reinterpret_cast<const char*>(&b), sizeof b);
    }
    EXPECT_EQ(io::read_ply(binary, "b.ply").points.line_break, (std::vector<std::uint8_t>{0, 1}));
}

// tests/data/good/range_grid_*.ply: a 4 x 5 grid (rows top to bottom) with holes
//     row 0: X X . X X      row 2: . . . . .  (no point: no scan line)
//     row 1: X . . X X      row 3: X X X . X
// whose 11 vertices are stored in a scrambled order, plus a 12th in no cell. Vertex of cell
// (r, c): x = c / 8, y = -r / 8, z = 0.5 + k / 64, intensity k / 32 with k = 5 r + c.
class ReadPlyRangeGrid : public testing::TestWithParam<const char*>
{
};

TEST_P(ReadPlyRangeGrid, IsAnOrganizedScanOneLinePerRowWithColumnsAsSampleIndices)
{
    Diagnostics d;
    const io::Geometry g = io::read(test::data_dir() / "good" / GetParam(), {}, &d);
    const ScanCloud& c = g.points;
    validate(c);
    EXPECT_TRUE(g.faces.empty());
    EXPECT_EQ(c.line_offsets, (std::vector<std::uint32_t>{0, 4, 7, 11}));
    EXPECT_EQ(c.sample_index, (std::vector<std::uint32_t>{0, 1, 3, 4, 0, 3, 4, 0, 1, 2, 4}));
    const int rows[] = {0, 1, 3};
    ASSERT_EQ(c.size(), 11u);
    ASSERT_TRUE(c.has_intensity()); // confidence is ignored, intensity kept
    EXPECT_FALSE(c.has_colors());
    for (std::size_t k = 0; k < c.line_count(); ++k)
    {
        const auto [begin, end] = c.line_range(k);
        for (std::size_t i = begin; i < end; ++i)
        {
            const int r = rows[k], col = static_cast<int>(c.sample_index[i]);
            const int cell = 5 * r + col;
            EXPECT_EQ(c.positions[i], Vec3f(col / 8.0f, -r / 8.0f, 0.5f + cell / 64.0f)) << i;
            EXPECT_EQ(c.intensity[i], cell / 32.0f) << i;
        }
    }
    ASSERT_EQ(d.warning_count, 1u);
    EXPECT_THAT(d.warnings[0], HasSubstr("1 vertices in no range_grid cell dropped"));
}

INSTANTIATE_TEST_SUITE_P(AsciiAndBigEndian, ReadPlyRangeGrid,
                         testing::Values("range_grid_ascii.ply", "range_grid_binary.ply"),
                         [](const auto& param_info)
                         {
                             std::string n = param_info.param;
                             return n.substr(0, n.find('.'));
                         });

TEST(ReadPly, RangeGridFacesAreRenumberedAndThoseOfDroppedVerticesDropped)
{
    // A 2 x 2 grid whose cells hold vertices 3 2 . 0 (vertex 1 and 4 in no cell); faces use the
    // file's numbering.
    const std::string text = "ply\nformat ascii 1.0\nobj_info num_cols 2\nobj_info num_rows 2\n"
                             "element vertex 5\nproperty float x\nproperty float y\n"
                             "property float z\nelement range_grid 4\n"
                             "property list uchar int vertex_indices\nelement face 2\n"
                             "property list uchar int vertex_indices\nend_header\n"
                             "1 1 0\n9 9 9\n1 0 0\n0 0 0\n8 8 8\n"
                             "1 3\n1 2\n0\n1 0\n"
                             "3 3 2 0\n3 0 1 2\n";
    Diagnostics d;
    const io::Geometry g = io::read_ply(text, "faces.ply", {}, &d);
    EXPECT_EQ(g.points.positions, (std::vector<Vec3f>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}));
    EXPECT_EQ(g.points.line_offsets, (std::vector<std::uint32_t>{0, 2, 3}));
    EXPECT_EQ(g.points.sample_index, (std::vector<std::uint32_t>{0, 1, 1}));
    ASSERT_EQ(g.faces.size(), 1u);
    EXPECT_EQ(g.faces[0], (Face{0, 1, 2}));
    ASSERT_EQ(d.warning_count, 1u);
    EXPECT_THAT(d.warnings[0], HasSubstr("faces.ply: 2 vertices in no range_grid cell dropped, "
                                         "with the 1 faces using them"));
}

TEST(ReadPly, LenientRangeGridTreatsABadCellAsEmpty)
{
    Diagnostics d;
    const io::Geometry g = io::read(
        test::data_dir() / "bad" / "ply_range_grid_index_out_of_range.ply", {.lenient = true}, &d);
    EXPECT_EQ(d.skipped, 1u);
    EXPECT_EQ(g.points.size(), 10u); // cell (0, 3) lost its point
    EXPECT_EQ(g.points.sample_index[2], 4u);
    validate(g.points);
}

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

struct BadPlyFile
{
    const char* name;
    const char* where; // "name:line: " or "name: " for binary data
    const char* says;
};

class ReadPlyBadFile : public testing::TestWithParam<BadPlyFile>
{
};

TEST_P(ReadPlyBadFile, IsAnErrorNamingFileAndPlace)
{
    const BadPlyFile bad = GetParam();
    EXPECT_THAT(
        [&] { (void)io::read(test::data_dir() / "bad" / bad.name); },
        ThrowsMessage<ParseError>(testing::AllOf(HasSubstr(bad.where), HasSubstr(bad.says))));
}

INSTANTIATE_TEST_SUITE_P(
    FailureModes, ReadPlyBadFile,
    testing::Values(
        BadPlyFile{"ply_bad_magic.ply", "ply_bad_magic.ply:1: ", "expected the PLY magic"},
        BadPlyFile{"ply_no_format.ply", "ply_no_format.ply:2: ", "expected a 'format' line"},
        BadPlyFile{"ply_unknown_type.ply", "ply_unknown_type.ply:4: ", "unknown type 'float128'"},
        BadPlyFile{"ply_missing_z.ply",
                   "ply_missing_z.ply:3: ", "element vertex has no property z"},
        BadPlyFile{"ply_ascii_truncated.ply",
                   "ply_ascii_truncated.ply:", "expected 2 vertex records"},
        BadPlyFile{"ply_face_index_out_of_range.ply",
                   "ply_face_index_out_of_range.ply:12: ", "vertex index 7 is out of range"},
        // Found by fuzz_ply: an index beyond any integer type must be reported, not converted.
        BadPlyFile{"ply_face_index_huge.ply", "ply_face_index_huge.ply:16: ", "is not an int"},
        // Found by fuzz_ply: two vertex elements with different layouts overflowed the reader.
        BadPlyFile{"ply_vertex_declared_twice.ply", "ply_vertex_declared_twice.ply:7: ",
                   "element vertex is declared twice (first on line 3)"},
        // Issue 11: values the header's types cannot hold, and counts that do not match.
        BadPlyFile{"ply_color_out_of_range.ply", "ply_color_out_of_range.ply:11: ",
                   "vertex 0: property red: 300 is not a uchar (a whole number in 0..255)"},
        BadPlyFile{"ply_face_index_fraction.ply", "ply_face_index_fraction.ply:13: ",
                   "face 0: list vertex_indices entry 1: 1.5 is not an int"},
        BadPlyFile{"ply_count_not_whole.ply", "ply_count_not_whole.ply:3: ",
                   "expected 'element <name> <count>', got 'element vertex 3.0'"},
        BadPlyFile{"ply_more_records_than_declared.ply", "ply_more_records_than_declared.ply:11: ",
                   "data after the last of the records the header declares (3 vertex)"},
        BadPlyFile{"ply_ascii_not_a_number.ply",
                   "ply_ascii_not_a_number.ply:8: ", "vertex 0: expected a number, got 'zero'"},
        BadPlyFile{"ply_binary_truncated.ply",
                   "ply_binary_truncated.ply: ", "binary data ends inside vertex"},
        BadPlyFile{"ply_huge_count.ply", "ply_huge_count.ply:3: ", "claims 99999999999 records"},
        BadPlyFile{"ply_nan_vertex.ply", "ply_nan_vertex.ply:8: ", "expected finite coordinates"},
        // Found by fuzz_ply: 4e62 is a finite double but no float; the cloud got an inf.
        BadPlyFile{"ply_coordinate_beyond_float.ply", "ply_coordinate_beyond_float.ply:9: ",
                   "vertex 1: expected finite coordinates (within the float range)"},
        BadPlyFile{"ply_no_end_header.ply", "ply_no_end_header.ply:", "expected 'end_header'"},
        BadPlyFile{"ply_range_grid_index_out_of_range.ply",
                   "ply_range_grid_index_out_of_range.ply:31: ",
                   "range_grid cell 3 (row 0, column 3): vertex index 99 is out of range (12 "
                   "vertices)"},
        BadPlyFile{"ply_range_grid_two_vertices.ply", "ply_range_grid_two_vertices.ply:35: ",
                   "range_grid cell 7 (row 1, column 2): expected 0 or 1 vertex indices, got 2"},
        BadPlyFile{"ply_range_grid_vertex_twice.ply", "ply_range_grid_vertex_twice.ply:30: ",
                   "range_grid cell 2 (row 0, column 2): vertex 7 is already in cell 0"},
        BadPlyFile{"ply_range_grid_wrong_count.ply", "ply_range_grid_wrong_count.ply:13: ",
                   "element range_grid has 19 cells, expected num_rows x num_cols = 4 x 5"},
        BadPlyFile{"ply_range_grid_no_rows.ply", "ply_range_grid_no_rows.ply:12: ",
                   "element range_grid needs 'obj_info num_cols <C>' and 'obj_info num_rows <R>'"},
        BadPlyFile{"ply_range_grid_binary_bad_index.ply", "ply_range_grid_binary_bad_index.ply: ",
                   "range_grid cell 6 (row 1, column 1): vertex index -1 is out of range"}),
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

// The --lenient contract of docs/FORMATS.md, as OBJ and OFF keep it: a bad vertex record is
// skipped, a face that uses it is dropped, and every other face still names its own vertices.
TEST(ReadPly, LenientSkipsABadVertexOfAMeshAndOnlyTheFacesThatUseIt)
{
    test::TempDir dir;
    const std::string header = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\n"
                               "property float y\nproperty float z\nelement face 2\n"
                               "property list uchar int vertex_indices\nend_header\n";
    for (const std::string bad : {"nan 0 0", "zero 0 0", "1 0", "1 0 0 7"})
    {
        const auto path = dir / "m.ply";
        test::write_file(path, header + "0 0 0\n" + bad + "\n1 0 0\n0 1 0\n1 1 0\n" +
                                   "3 0 1 2\n3 2 3 4\n");
        EXPECT_THROW((void)io::read(path), ParseError) << bad;
        Diagnostics d;
        const auto g = io::read(path, {.lenient = true}, &d);
        ASSERT_EQ(g.points.size(), 4u) << bad;
        ASSERT_EQ(g.faces.size(), 1u) << bad; // the face using vertex 1 is gone
        // File vertices 2, 3, 4 are stored as 1, 2, 3: the kept face still joins (1,0,0),
        // (0,1,0) and (1,1,0).
        EXPECT_EQ(g.points.positions[g.faces[0][0]], Vec3f(1, 0, 0)) << bad;
        EXPECT_EQ(g.points.positions[g.faces[0][1]], Vec3f(0, 1, 0)) << bad;
        EXPECT_EQ(g.points.positions[g.faces[0][2]], Vec3f(1, 1, 0)) << bad;
        EXPECT_EQ(d.skipped, 2u) << bad; // the vertex and the face
    }
}

TEST(ReadPly, LenientKeepsTheCompleteRecordsOfATruncatedFile)
{
    test::TempDir dir;
    ScanCloud c;
    for (int i = 0; i < 10; ++i)
        c.positions.emplace_back(static_cast<float>(i), 0.f, 0.f);
    c.end_line();
    const std::vector<Face> faces{{0, 1, 2}, {2, 3, 4}, {7, 8, 9}};
    for (const io::Encoding encoding : {io::Encoding::BinaryLittleEndian, io::Encoding::Ascii})
    {
        const auto path = dir / "t.ply";
        io::write(c, faces, path, {.encoding = encoding});
        const std::string full = test::read_file(path);
        // Cut inside the vertex records: 6 whole vertices survive (binary: 12 bytes each).
        const std::size_t header = full.find("end_header\n") + 11;
        std::size_t cut = header + 6 * 12 + 5;
        if (encoding == io::Encoding::Ascii)
        {
            cut = header;
            for (int line = 0; line < 6; ++line)
                cut = full.find('\n', cut) + 1;
            cut += 2;
        }
        test::write_file(path, full.substr(0, cut));
        EXPECT_THROW((void)io::read(path), ParseError);
        Diagnostics d;
        const auto g = io::read(path, {.lenient = true}, &d);
        EXPECT_EQ(g.points.size(), 6u); // ascii: the cut 7th line is a short record, skipped
        EXPECT_TRUE(g.faces.empty());   // the face records were never reached
        EXPECT_GE(d.skipped, 1u);
    }
}

} // namespace
} // namespace colorsurf
