// SPDX-License-Identifier: MIT
// Tests of io/pcd.h: ascii, binary and binary_compressed, organized clouds, packed colors,
// VIEWPOINT, errors and round trips (SPEC §1).
#include "colorsurf/core/error.h"
#include "colorsurf/io/io.h"
#include "colorsurf/io/pcd.h"
#include "support/test_util.h"

#include <Eigen/Geometry>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace colorsurf::io
{
namespace
{

using testing::HasSubstr;
using testing::Not;
using testing::ThrowsMessage;

ScanCloud read_pcd_text(std::string_view text, const ReadOptions& options = {},
                        Diagnostics* diagnostics = nullptr)
{
    return read_pcd(text, "mem.pcd", options, diagnostics);
}

std::string write_bytes(const ScanCloud& cloud, const WriteOptions& options = {})
{
    test::TempDir dir;
    const auto path = dir / "out.pcd";
    {
        AtomicWriter out(path);
        write_pcd(cloud, out, options);
        out.commit();
    }
    return test::read_file(path);
}

std::string header(const std::string& fields, const std::string& sizes, const std::string& types,
                   const std::string& counts, int width, int height, const std::string& data,
                   const std::string& viewpoint = "0 0 0 1 0 0 0")
{
    return "# .PCD v0.7\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + sizes + "\nTYPE " + types +
           "\nCOUNT " + counts + "\nWIDTH " + std::to_string(width) + "\nHEIGHT " +
           std::to_string(height) + "\nVIEWPOINT " + viewpoint + "\nPOINTS " +
           std::to_string(width * height) + "\nDATA " + data + "\n";
}

template <class T>
void append(std::string& out, T v)
{
    char bytes[sizeof v];
    std::memcpy(bytes, &v, sizeof v);
    out.append(bytes, sizeof v);
}

/// A small LZF compressor (greedy, exhaustive search over the 8 KB window), independent of the
/// reader's decompressor, so binary_compressed fixtures can be produced here.
std::string lzf_compress(std::string_view in)
{
    std::string out;
    std::string literals;
    auto flush = [&]
    {
        for (std::size_t at = 0; at < literals.size(); at += 32)
        {
            const std::size_t n = std::min<std::size_t>(32, literals.size() - at);
            out.push_back(static_cast<char>(n - 1));
            out.append(literals, at, n);
        }
        literals.clear();
    };
    std::size_t i = 0;
    while (i < in.size())
    {
        std::size_t best_len = 0, best_distance = 0;
        for (std::size_t distance = 1; distance <= std::min<std::size_t>(i, 8192); ++distance)
        {
            std::size_t len = 0;
            while (i + len < in.size() && len < 264 && in[i - distance + len] == in[i + len])
                ++len;
            if (len > best_len)
            {
                best_len = len;
                best_distance = distance;
            }
        }
        if (best_len < 3)
        {
            literals.push_back(in[i++]);
            continue;
        }
        flush();
        const std::size_t d = best_distance - 1, l = best_len - 2;
        if (l < 7)
            out.push_back(static_cast<char>((l << 5) | (d >> 8)));
        else
        {
            out.push_back(static_cast<char>((7 << 5) | (d >> 8)));
            out.push_back(static_cast<char>(l - 7));
        }
        out.push_back(static_cast<char>(d & 0xff));
        i += best_len;
    }
    flush();
    return out;
}

/// Turns a binary PCD whose fields are all 4-byte scalars (what write_pcd writes) into
/// binary_compressed: field-by-field layout, LZF, size header.
std::string to_compressed(const std::string& binary, std::size_t* compressed_size = nullptr)
{
    const std::string marker = "DATA binary\n";
    const std::size_t at = binary.find(marker);
    EXPECT_NE(at, std::string::npos);
    const std::size_t fields_at = binary.find("FIELDS ");
    std::istringstream fields_line(
        binary.substr(fields_at + 7, binary.find('\n', fields_at) - fields_at - 7));
    std::size_t fields = 0;
    for (std::string name; fields_line >> name;)
        ++fields;
    const std::string data = binary.substr(at + marker.size());
    const std::size_t stride = 4 * fields, points = data.size() / stride;
    std::string soa;
    for (std::size_t f = 0; f < fields; ++f)
        for (std::size_t i = 0; i < points; ++i)
            soa.append(data, i * stride + 4 * f, 4);
    const std::string packed = lzf_compress(soa);
    if (compressed_size)
        *compressed_size = packed.size();
    std::string out = binary.substr(0, at) + "DATA binary_compressed\n";
    append(out, static_cast<std::uint32_t>(packed.size()));
    append(out, static_cast<std::uint32_t>(soa.size()));
    return out + packed;
}

/// An organized scan with gaps, colors, intensity and normals.
ScanCloud make_pcd_scan(int lines, int columns, const Vec3d& origin = Vec3d::Zero())
{
    ScanCloud cloud;
    cloud.origin = origin;
    for (int k = 0; k < lines; ++k)
    {
        for (int c = 0; c < columns; ++c)
        {
            if ((c * 3 + k) % 5 == 4)
                continue;
            const double u = 0.011 * c, v = 0.017 * k;
            const double h = 0.1 * std::sin(9 * u) * std::cos(4 * v);
            cloud.positions.emplace_back(static_cast<float>(u), static_cast<float>(v),
                                         static_cast<float>(h));
            cloud.colors.push_back({static_cast<std::uint8_t>(c * 29),
                                    static_cast<std::uint8_t>(255 - k * 7),
                                    static_cast<std::uint8_t>(c ^ k)});
            cloud.intensity.push_back(0.001f * static_cast<float>(c * k));
            const Vec3f n =
                Vec3f(-0.9f * std::cos(9 * static_cast<float>(u)), 0.1f, 1.0f).normalized();
            cloud.normals.push_back(n);
            cloud.sample_index.push_back(static_cast<std::uint32_t>(c));
        }
        cloud.end_line();
    }
    return cloud;
}

void expect_same(const ScanCloud& back, const ScanCloud& cloud)
{
    validate(back);
    EXPECT_EQ(back.line_offsets, cloud.line_offsets);
    EXPECT_EQ(back.sample_index, cloud.sample_index);
    EXPECT_EQ(back.colors, cloud.colors);
    EXPECT_EQ(back.intensity, cloud.intensity);
    EXPECT_EQ(back.normals, cloud.normals);
    EXPECT_EQ(back.origin, cloud.origin);
    EXPECT_EQ(back.positions, cloud.positions);
}

TEST(WritePcd, BinaryRoundTripKeepsLinesGapsAndChannels)
{
    const ScanCloud cloud = make_pcd_scan(6, 17);
    const std::string bytes = write_bytes(cloud);
    EXPECT_THAT(bytes, HasSubstr("\nWIDTH 17\nHEIGHT 6\n"));
    EXPECT_THAT(bytes, HasSubstr("\nDATA binary\n"));
    expect_same(read_pcd_text(bytes), cloud);
}

TEST(WritePcd, AsciiRoundTripKeepsLinesGapsAndChannels)
{
    const ScanCloud cloud = make_pcd_scan(4, 11);
    const std::string bytes = write_bytes(cloud, {.encoding = Encoding::Ascii});
    EXPECT_THAT(bytes, HasSubstr("\nDATA ascii\n"));
    EXPECT_THAT(bytes, HasSubstr("FIELDS x y z rgb intensity normal_x normal_y normal_z\n"));
    expect_same(read_pcd_text(bytes), cloud);
}

TEST(WritePcd, OneLineCloudIsUnorganized)
{
    ScanCloud cloud;
    cloud.positions = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
    cloud.end_line();
    const std::string bytes = write_bytes(cloud, {.encoding = Encoding::Ascii});
    EXPECT_THAT(bytes, HasSubstr("\nWIDTH 3\nHEIGHT 1\n"));
    EXPECT_THAT(bytes, HasSubstr("DATA ascii\n1 2 3\n4 5 6\n7 8 9\n"));
    const ScanCloud back = read_pcd_text(bytes);
    EXPECT_EQ(back.positions, cloud.positions);
    EXPECT_FALSE(back.has_sample_index());
    EXPECT_FALSE(back.has_colors());
}

TEST(WritePcd, LeftPacksLinesWithoutSampleIndex)
{
    ScanCloud cloud;
    cloud.positions = {{1, 0, 0}, {2, 0, 0}, {1, 1, 0}};
    cloud.line_offsets = {0, 2, 3};
    const ScanCloud back = read_pcd_text(write_bytes(cloud));
    EXPECT_EQ(back.positions, cloud.positions);
    EXPECT_EQ(back.line_offsets, cloud.line_offsets);
    EXPECT_EQ(back.sample_index, (std::vector<std::uint32_t>{0, 1, 0}));
}

TEST(WritePcd, LargeCoordinatesRoundTripExactlyThroughTheViewpoint)
{
    const Vec3d origin(1.0e6, -2.5e6, 120.0);
    const ScanCloud cloud = make_pcd_scan(3, 8, origin);
    for (const Encoding encoding : {Encoding::Default, Encoding::Ascii})
    {
        const std::string bytes = write_bytes(cloud, {.encoding = encoding});
        EXPECT_THAT(bytes, Not(HasSubstr("VIEWPOINT 0 0 0 "))); // the shift is stored there
        const ScanCloud back = read_pcd_text(bytes);
        expect_same(back, cloud);
        double worst = 0;
        for (std::size_t i = 0; i < cloud.size(); ++i)
            worst = std::max(worst, (back.world(i) - cloud.world(i)).cwiseAbs().maxCoeff());
        EXPECT_LT(worst, 1e-4);
    }
}

TEST(WritePcd, RejectsBigEndianAndUnplaceableSamples)
{
    ScanCloud cloud;
    cloud.positions = {{1, 2, 3}, {1, 2, 4}, {1, 2, 5}};
    cloud.line_offsets = {0, 2, 3};
    test::TempDir dir;
    AtomicWriter out(dir / "x.pcd");
    EXPECT_THROW(write_pcd(cloud, out, {.encoding = Encoding::BinaryBigEndian}), InvalidInput);
    cloud.sample_index = {4, 1, 0};
    EXPECT_THAT([&] { write_pcd(cloud, out); },
                ThrowsMessage<InvalidInput>(HasSubstr("sample_index must increase")));
}

TEST(ReadPcd, BinaryCompressedDecodesLikeBinary)
{
    const ScanCloud cloud = make_pcd_scan(5, 20);
    const std::string binary = write_bytes(cloud);
    std::size_t compressed_size = 0;
    const std::string compressed = to_compressed(binary, &compressed_size);
    // The fixture must exercise back-references, not only literal runs.
    EXPECT_LT(compressed_size, binary.size() - binary.find("DATA binary\n") - 12);
    expect_same(read_pcd_text(compressed), cloud);
}

TEST(ReadPcd, CompressedDataThatWouldDecodeFarBeyondTheFileIsRefusedBeforeAllocating)
{
    ScanCloud flat; // all-equal points: LZF packs them tightly
    for (int i = 0; i < 3000; ++i)
        flat.positions.emplace_back(1.f, 2.f, 3.f);
    flat.end_line();
    const std::string compressed = to_compressed(write_bytes(flat));
    const double ratio = 36000.0 / static_cast<double>(compressed.size());
    ASSERT_GT(ratio, 4.0);
    // Under the ratio: read. Over it (and without the 256 MiB allowance): refused, naming the
    // flag that raises the limit.
    const ReadOptions loose{.max_expansion = ratio * 2, .decoded_bytes_floor = 0};
    EXPECT_EQ(read_pcd_text(compressed, loose).size(), 3000u);
    const ReadOptions tight{.max_expansion = 2, .decoded_bytes_floor = 0};
    EXPECT_THAT([&] { (void)read_pcd_text(compressed, tight); },
                ThrowsMessage<ParseError>(HasSubstr("raise the limit with --max-expansion")));
    EXPECT_EQ(read_pcd_text(compressed).size(), 3000u); // the defaults allow 256 MiB anyway
}

TEST(ReadPcd, LiteralOnlyLzfStream)
{
    std::string soa;
    for (float v : {1.0f, 4.0f, 2.0f, 5.0f, 3.0f, 6.0f})
        append(soa, v);
    std::string text = header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "binary_compressed");
    append(text, std::uint32_t{25});
    append(text, std::uint32_t{24});
    text += static_cast<char>(23);
    text += soa;
    const ScanCloud cloud = read_pcd_text(text);
    EXPECT_EQ(cloud.positions, (std::vector<Vec3f>{{1, 2, 3}, {4, 5, 6}}));
}

// Issue 27: a coordinate of doubles that float would hold as 0 (1e-300) was read as 0, while one
// beyond float's largest was refused: one rule both ways, with and without a viewpoint.
TEST(ReadPcd, Issue27_ADoubleCoordinateBelowFloatsRangeIsRefusedLikeOneBeyondIt)
{
    for (const std::string viewpoint : {"0 0 0 1 0 0 0", "5 0 0 1 0 0 0"})
    {
        std::string text = header("x y z", "8 8 8", "F F F", "1 1 1", 3, 1, "binary", viewpoint);
        for (const double v : {0.0, 0.0, 0.0, 1.0, 1e-300, 0.0, 2.0, 0.0, 1e-40})
            append(text, v);
        EXPECT_THAT(
            [&] { (void)read_pcd_text(text, {.apply_viewpoint = true}); },
            ThrowsMessage<ParseError>(HasSubstr("point 1: coordinates outside the float range")))
            << viewpoint;
        Diagnostics d;
        const ScanCloud cloud = read_pcd_text(text, {.lenient = true, .apply_viewpoint = true}, &d);
        EXPECT_EQ(cloud.size(), 2u) << viewpoint;
        EXPECT_EQ(d.skipped, 1u) << viewpoint;
    }
}

TEST(ReadPcd, OrganizedRowsAreLinesAndNanPointsAreGaps)
{
    const std::string text = header("x y z", "4 4 4", "F F F", "1 1 1", 3, 3, "ascii") +
                             "0 0 1\nnan nan nan\n2 0 1\n"
                             "0 1 1\n1 1 1\n2 1 nan\n"
                             "nan 0 0\nnan 0 0\nnan 0 0\n";
    Diagnostics diagnostics;
    const ScanCloud cloud = read_pcd_text(text, {}, &diagnostics);
    validate(cloud);
    EXPECT_EQ(cloud.line_offsets, (std::vector<std::uint32_t>{0, 2, 4}));
    EXPECT_EQ(cloud.sample_index, (std::vector<std::uint32_t>{0, 2, 0, 1}));
    EXPECT_EQ(cloud.positions[1], Vec3f(2, 0, 1));
    EXPECT_EQ(diagnostics.warning_count, 0u);
}

TEST(ReadPcd, UnorganizedCloudDropsNanPointsWithAWarning)
{
    const std::string text = header("x y z", "4 4 4", "F F F", "1 1 1", 4, 1, "ascii") +
                             "1 2 3\nnan 2 3\n4 5 6\n1 nan 1\n";
    Diagnostics diagnostics;
    const ScanCloud cloud = read_pcd_text(text, {}, &diagnostics);
    EXPECT_EQ(cloud.size(), 2u);
    EXPECT_EQ(cloud.line_count(), 1u);
    EXPECT_FALSE(cloud.has_sample_index());
    ASSERT_EQ(diagnostics.warning_count, 1u);
    EXPECT_THAT(diagnostics.warnings[0], HasSubstr("2 points with NaN coordinates dropped"));
}

TEST(ReadPcd, PackedColorsDecodeFromFloatAndUint)
{
    const Rgb8 a{200, 100, 50}, b{1, 2, 3};
    const std::uint32_t pa = 0x00C86432u;             // 0x00RRGGBB as PCL packs rgb
    const std::uint32_t pb = 0xFF000000u | 0x010203u; // opaque rgba: a NaN as a float
    // Binary rgb F4 (the bits of the float are the color).
    std::string f4 = header("x y z rgb", "4 4 4 4", "F F F F", "1 1 1 1", 2, 1, "binary");
    for (std::uint32_t packed : {pa, pb})
    {
        for (float v : {1.0f, 2.0f, 3.0f})
            append(f4, v);
        append(f4, std::bit_cast<float>(packed));
    }
    EXPECT_EQ(read_pcd_text(f4).colors, (std::vector<Rgb8>{a, b}));
    // Binary rgba U4.
    std::string u4 = header("x y z rgba", "4 4 4 4", "F F F U", "1 1 1 1", 2, 1, "binary");
    for (std::uint32_t packed : {pa, pb})
    {
        for (float v : {1.0f, 2.0f, 3.0f})
            append(u4, v);
        append(u4, packed);
    }
    EXPECT_EQ(read_pcd_text(u4).colors, (std::vector<Rgb8>{a, b}));
    // Ascii: the integer (PCL writes it even for TYPE F) and the float spelled out.
    char float_text[64];
    const float as_float = std::bit_cast<float>(pa);
    *std::to_chars(float_text, float_text + 63, as_float).ptr = '\0';
    const std::string ascii = header("x y z rgb", "4 4 4 4", "F F F F", "1 1 1 1", 3, 1, "ascii") +
                              "1 2 3 " + std::to_string(pa) + "\n1 2 3 " + std::to_string(pb) +
                              "\n1 2 3 " + float_text + "\n";
    EXPECT_EQ(read_pcd_text(ascii).colors, (std::vector<Rgb8>{a, b, a}));
}

TEST(ReadPcd, ApplyViewpointRotatesThenTranslatesPointsAndRotatesNormals)
{
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
    const Vec3d t(10, 20, 30);
    char vp[256];
    std::snprintf(vp, sizeof vp, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g", t.x(), t.y(), t.z(),
                  q.w(), q.x(), q.y(), q.z());
    const std::string text = header("x y z normal_x normal_y normal_z", "4 4 4 4 4 4",
                                    "F F F F F F", "1 1 1 1 1 1", 2, 1, "ascii", vp) +
                             "1 0 0 0 0 1\n0.5 -2 4 1 0 0\n";
    std::optional<Viewpoint> viewpoint;
    const ScanCloud cloud =
        read_pcd(text, "vp.pcd", {.apply_viewpoint = true}, nullptr, &viewpoint);
    ASSERT_TRUE(viewpoint.has_value());
    EXPECT_TRUE(viewpoint->applied);
    ASSERT_EQ(cloud.size(), 2u);
    const Vec3d p[2] = {{1, 0, 0}, {0.5, -2, 4}};
    const Vec3d n[2] = {{0, 0, 1}, {1, 0, 0}};
    for (std::size_t i = 0; i < 2; ++i)
    {
        EXPECT_LT((cloud.world(i) - (q * p[i] + t)).norm(), 1e-5) << i;
        EXPECT_LT((cloud.normals[i].cast<double>() - q * n[i]).norm(), 1e-6) << i;
    }
    EXPECT_GT((cloud.world(0) - (p[0] + t)).norm(), 0.1); // the rotation did something
}

// A PCD with a sensor pose: VIEWPOINT t q (rotation 0.7 rad about (1, 2, 3)).
std::string posed_pcd(const Vec3d& t, Eigen::Quaterniond& q)
{
    q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
    char vp[256];
    std::snprintf(vp, sizeof vp, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g", t.x(), t.y(), t.z(),
                  q.w(), q.x(), q.y(), q.z());
    return header("x y z normal_x normal_y normal_z", "4 4 4 4 4 4", "F F F F F F", "1 1 1 1 1 1",
                  2, 1, "ascii", vp) +
           "1 0 0 0 0 1\n0.5 -2 4 1 0 0\n";
}

TEST(ReadPcd, PointsStayAsStoredAndTheViewpointIsReported)
{
    // PCL and CloudCompare keep points as stored; VIEWPOINT is the sensor pose beside them.
    Eigen::Quaterniond q;
    const Vec3d t(10, 20, 3.0e6);
    const std::string text = posed_pcd(t, q);
    std::optional<Viewpoint> viewpoint;
    Diagnostics d;
    const ScanCloud cloud = read_pcd(text, "vp.pcd", {}, &d, &viewpoint);
    EXPECT_EQ(d.warning_count, 0u);
    EXPECT_EQ(cloud.origin, Vec3d::Zero());
    EXPECT_EQ(cloud.positions, (std::vector<Vec3f>{{1, 0, 0}, {0.5f, -2, 4}}));
    EXPECT_EQ(cloud.normals, (std::vector<Vec3f>{{0, 0, 1}, {1, 0, 0}}));
    ASSERT_TRUE(viewpoint.has_value());
    EXPECT_FALSE(viewpoint->applied);
    EXPECT_EQ(viewpoint->origin, t);
    EXPECT_LT((viewpoint->orientation.coeffs() - q.coeffs()).norm(), 1e-12);

    // io::read keeps it in the Geometry, and applies it on request.
    test::TempDir dir;
    test::write_file(dir / "vp.pcd", text);
    const io::Geometry g = io::read(dir / "vp.pcd");
    ASSERT_TRUE(g.viewpoint.has_value());
    EXPECT_EQ(g.viewpoint->origin, t);
    EXPECT_EQ(g.points.positions, cloud.positions);
    const io::Geometry moved = io::read(dir / "vp.pcd", {.apply_viewpoint = true});
    ASSERT_TRUE(moved.viewpoint.has_value());
    EXPECT_TRUE(moved.viewpoint->applied);
    EXPECT_LT((moved.points.world(1) - (q * Vec3d(0.5, -2, 4) + t)).norm(), 1e-4);
}

TEST(ReadPcd, AnIdentityViewpointIsNoViewpoint)
{
    for (const char* vp : {"0 0 0 1 0 0 0", "0 0 0 2 0 0 0"})
    {
        std::optional<Viewpoint> viewpoint = Viewpoint{};
        (void)read_pcd(header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "ascii", vp) + "1 2 3\n",
                       "id.pcd", {}, nullptr, &viewpoint);
        EXPECT_FALSE(viewpoint.has_value()) << vp;
    }
}

TEST(ReadPcd, TheGlobalShiftOfColorsurfsOwnFilesIsNoViewpoint)
{
    // colorsurf stores ScanCloud::origin as the VIEWPOINT translation and signs its files; a
    // file without the signature (rewritten by PCL, which drops comments) has a sensor origin.
    const ScanCloud cloud = make_pcd_scan(3, 8, Vec3d(1.0e6, -2.5e6, 120.0));
    const std::string bytes = write_bytes(cloud);
    std::optional<Viewpoint> viewpoint;
    expect_same(read_pcd(bytes, "own.pcd", {}, nullptr, &viewpoint), cloud);
    EXPECT_FALSE(viewpoint.has_value());

    const std::string unsigned_bytes = bytes.substr(bytes.find('\n') + 1);
    const ScanCloud as_stored = read_pcd(unsigned_bytes, "pcl.pcd", {}, nullptr, &viewpoint);
    EXPECT_EQ(as_stored.origin, Vec3d::Zero());
    EXPECT_EQ(as_stored.positions, cloud.positions);
    ASSERT_TRUE(viewpoint.has_value());
    EXPECT_EQ(viewpoint->origin, cloud.origin);
    expect_same(read_pcd(unsigned_bytes, "pcl.pcd", {.apply_viewpoint = true}), cloud);
}

TEST(ReadPcd, PaddingAfterTheDataIsSilent)
{
    // PCL writes the compressed block and may size the file beyond it (older versions stretch
    // every binary file to a page beyond the data).
    const ScanCloud cloud = make_pcd_scan(4, 9);
    const std::string binary = write_bytes(cloud);
    const std::string compressed = to_compressed(binary);
    for (const std::string& tail : {std::string(3000, '\0'), std::string("\x01\x02junk")})
    {
        Diagnostics d;
        expect_same(read_pcd_text(compressed + tail, {}, &d), cloud);
        EXPECT_EQ(d.warning_count, 0u);
    }
    Diagnostics zeros;
    expect_same(read_pcd_text(binary + std::string(3000, '\0'), {}, &zeros), cloud);
    EXPECT_EQ(zeros.warning_count, 0u);
    // Other bytes after binary points may mean a wrong header: a warning, still.
    Diagnostics junk;
    expect_same(read_pcd_text(binary + "junk", {}, &junk), cloud);
    ASSERT_EQ(junk.warning_count, 1u);
    EXPECT_THAT(junk.warnings[0], HasSubstr("4 bytes after the last point ignored"));
}

TEST(ReadPcd, SkipsOtherFieldsWithCountsAndReadsAnyIntensityType)
{
    // Record: x y z (F8), descriptor (F4 x 3), label (U2), intensity (U1), padding (I1 x 3).
    std::string binary = header("x y z descriptor label intensity _", "8 8 8 4 2 1 1",
                                "F F F F U U I", "1 1 1 3 1 1 3", 2, 1, "binary");
    std::string ascii = header("x y z descriptor label intensity _", "8 8 8 4 2 1 1",
                               "F F F F U U I", "1 1 1 3 1 1 3", 2, 1, "ascii");
    const double xyz[2][3] = {{1.0e6 + 0.123456, 2.5, -3.25}, {4.0, 5.0, 6.0}};
    const std::uint8_t intensity[2] = {17, 250};
    for (int i = 0; i < 2; ++i)
    {
        for (double v : xyz[i])
            append(binary, v);
        for (float v : {9.0f, 8.0f, 7.0f})
            append(binary, v);
        append(binary, std::uint16_t{65535});
        append(binary, intensity[i]);
        binary.append("\x01\x02\x03", 3);
        char line[200];
        std::snprintf(line, sizeof line, "%.17g %.17g %.17g 9 8 7 65535 %u 1 2 3\n", xyz[i][0],
                      xyz[i][1], xyz[i][2], unsigned{intensity[i]});
        ascii += line;
    }
    for (const std::string& text : {binary, ascii})
    {
        const ScanCloud cloud = read_pcd_text(text);
        ASSERT_EQ(cloud.size(), 2u);
        EXPECT_EQ(cloud.intensity, (std::vector<float>{17.0f, 250.0f}));
        for (std::size_t i = 0; i < 2; ++i)
            EXPECT_LT((cloud.world(i) - Vec3d(xyz[i][0], xyz[i][1], xyz[i][2])).norm(), 1e-6);
        EXPECT_NE(cloud.origin, Vec3d::Zero()); // F8 survey coordinates were shifted
    }
}

TEST(ReadPcd, LenientSkipsBadLinesAndKeepsColumns)
{
    const std::string text = header("x y z", "4 4 4", "F F F", "1 1 1", 3, 2, "ascii") +
                             "0 0 0\n1 0 oops\n2 0 0\n0 1 0\n1 1\n2 1 0\n";
    EXPECT_THAT([&] { (void)read_pcd_text(text); },
                ThrowsMessage<ParseError>(HasSubstr("mem.pcd:13: expected 3 numbers per point")));
    Diagnostics diagnostics;
    const ScanCloud cloud = read_pcd_text(text, {.lenient = true}, &diagnostics);
    EXPECT_EQ(diagnostics.skipped, 2u);
    EXPECT_EQ(cloud.line_offsets, (std::vector<std::uint32_t>{0, 2, 4}));
    EXPECT_EQ(cloud.sample_index, (std::vector<std::uint32_t>{0, 2, 0, 2}));
}

TEST(ReadPcd, LenientSkipsInfiniteBinaryPoints)
{
    const std::string text = test::read_file(test::data_dir() / "bad" / "pcd_binary_infinite.pcd");
    Diagnostics diagnostics;
    const ScanCloud cloud = read_pcd_text(text, {.lenient = true}, &diagnostics);
    EXPECT_EQ(cloud.size(), 2u);
    EXPECT_EQ(diagnostics.skipped, 1u);
    ASSERT_FALSE(diagnostics.warnings.empty());
    EXPECT_THAT(diagnostics.warnings[0], HasSubstr("point 1:"));
}

TEST(ReadPcd, EmptyInputIsAnEmptyCloudWithAWarning)
{
    Diagnostics diagnostics;
    const ScanCloud cloud = read_pcd_text("", {}, &diagnostics);
    EXPECT_TRUE(cloud.empty());
    ASSERT_EQ(diagnostics.warning_count, 1u);
    EXPECT_THAT(diagnostics.warnings[0], HasSubstr("empty"));
    // A header with no points is a valid empty cloud, and needs no warning.
    Diagnostics quiet;
    const ScanCloud none =
        read_pcd_text(header("x y z", "4 4 4", "F F F", "1 1 1", 0, 1, "binary"), {}, &quiet);
    EXPECT_TRUE(none.empty());
    EXPECT_EQ(quiet.warning_count, 0u);
}

TEST(ReadPcd, ReportsProgress)
{
    ScanCloud cloud;
    for (int i = 0; i < 200000; ++i)
        cloud.positions.emplace_back(static_cast<float>(i), 1.0f, 2.0f);
    cloud.end_line();
    const std::string bytes = write_bytes(cloud);
    std::size_t calls = 0, last = 0;
    Progress progress(
        [&](std::string_view stage, std::size_t done, std::size_t total)
        {
            EXPECT_EQ(stage, "read pcd");
            EXPECT_LE(done, total);
            last = done;
            ++calls;
        });
    (void)read_pcd_text(bytes, {.progress = &progress});
    EXPECT_GE(calls, 2u);
    EXPECT_EQ(last, bytes.size());
}

struct BadPcdFile
{
    const char* name;
    const char* where; // "<line>" or ": point <i>" style suffix after the file name
    const char* gist;
};

class ReadPcdBadFile : public testing::TestWithParam<BadPcdFile>
{
};

TEST_P(ReadPcdBadFile, NamesFileLineOrPointAndWhatWasExpected)
{
    const BadPcdFile bad = GetParam();
    const auto path = test::data_dir() / "bad" / bad.name;
    const std::string text = test::read_file(path);
    const std::string where = std::string(bad.name) + bad.where;
    EXPECT_THAT([&] { (void)read_pcd(text, path); }, ThrowsMessage<ParseError>(HasSubstr(where)));
    EXPECT_THAT([&] { (void)read_pcd(text, path); },
                ThrowsMessage<ParseError>(HasSubstr(bad.gist)));
    // Header and binary layout errors are structural: lenient reading fails the same way (bad
    // points are what lenient skips, and a file cut short keeps its complete points, as every
    // reader does: docs/FORMATS.md).
    const std::string_view name = bad.name;
    if (name == "pcd_binary_truncated.pcd" || name == "pcd_binary_huge_claim.pcd")
    {
        Diagnostics d;
        const ScanCloud kept = read_pcd(text, path, {.lenient = true}, &d);
        EXPECT_EQ(kept.size(), name == "pcd_binary_truncated.pcd" ? 2u : 1u);
        EXPECT_EQ(d.skipped, 1u);
    }
    else if (name.find("ascii") == std::string_view::npos &&
             name.find("infinite") == std::string_view::npos)
    {
        EXPECT_THROW((void)read_pcd(text, path, {.lenient = true}), ParseError);
    }
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, ReadPcdBadFile,
    testing::Values(
        BadPcdFile{"pcd_points_not_width_x_height.pcd",
                   ":10: ", "expected POINTS = WIDTH x HEIGHT = 4, got 3"},
        BadPcdFile{"pcd_size_count_mismatch.pcd",
                   ":4: ", "expected 3 SIZE values (one per field in FIELDS, line 3), got 2"},
        BadPcdFile{"pcd_type_count_mismatch.pcd", ":5: ", "expected 3 TYPE values"},
        BadPcdFile{"pcd_count_count_mismatch.pcd", ":6: ", "expected 3 COUNT values"},
        BadPcdFile{"pcd_unknown_type.pcd", ":5: ", "expected types I, U or F, got 'TYPE F F X'"},
        BadPcdFile{"pcd_bad_size.pcd", ":4: ", "expected sizes of 1, 2, 4 or 8 bytes"},
        BadPcdFile{"pcd_half_float.pcd", ":5: ",
                   "expected TYPE F fields of SIZE 4 or 8, got F with SIZE 2 for field 'z'"},
        BadPcdFile{"pcd_no_z_field.pcd", ":3: ", "expected fields x, y and z, found no 'z'"},
        BadPcdFile{"pcd_integer_coordinates.pcd", ":5: ", "expected field 'y' of TYPE F"},
        BadPcdFile{"pcd_rgb_two_bytes.pcd", ":4: ", "expected field 'rgb' of SIZE 4"},
        BadPcdFile{"pcd_no_data_line.pcd",
                   ":9: ", "expected a DATA line ending the header, got the end"},
        BadPcdFile{"pcd_bad_data_kind.pcd",
                   ":11: ", "expected DATA ascii, binary or binary_compressed, got 'DATA zipped'"},
        BadPcdFile{"pcd_no_width.pcd", ":8: ", "expected a WIDTH line before DATA"},
        BadPcdFile{"pcd_unknown_keyword.pcd", ":6: ", "expected a PCD header line"},
        BadPcdFile{"pcd_short_viewpoint.pcd",
                   ":8: ", "expected VIEWPOINT tx ty tz qw qx qy qz (7 numbers)"},
        BadPcdFile{"pcd_zero_quaternion.pcd", ":8: ", "non-zero length"},
        BadPcdFile{"pcd_negative_width.pcd", ":7: ", "expected WIDTH and one whole number"},
        BadPcdFile{"pcd_ascii_bad_line.pcd", ":13: ",
                   "expected 3 numbers per point (FIELDS with their COUNT), got '1 2 oops'"},
        BadPcdFile{"pcd_ascii_short_line.pcd", ":13: ", "expected 3 numbers per point"},
        BadPcdFile{"pcd_ascii_truncated.pcd",
                   ":14: ", "expected 4 points (POINTS, line 10), got 2"},
        BadPcdFile{"pcd_ascii_infinite.pcd", ":13: ", "infinite coordinate"},
        BadPcdFile{"pcd_ascii_bad_rgb.pcd", ":12: ", "expected a packed color"},
        BadPcdFile{"pcd_binary_truncated.pcd",
                   ": point 2: ", "binary data ends after 26 bytes, expected 48"},
        BadPcdFile{"pcd_binary_huge_claim.pcd", ": point 1: ", "binary data ends after 12 bytes"},
        BadPcdFile{"pcd_binary_infinite.pcd", ": point 1: ", "infinite coordinate"},
        BadPcdFile{"pcd_compressed_size_mismatch.pcd", ": binary_compressed",
                   "uncompressed size 36 does not match POINTS x point size = 24"},
        BadPcdFile{"pcd_compressed_bad_backref.pcd", ": binary_compressed",
                   "corrupt LZF stream at byte 0 (back-reference before the start"},
        BadPcdFile{"pcd_compressed_data_cut.pcd", ": binary_compressed",
                   "compressed size 25 exceeds the 10 bytes"},
        BadPcdFile{"pcd_compressed_huge_claim.pcd", ": binary_compressed",
                   "4 compressed bytes cannot hold 3600000000 bytes"}),
    test::fixture_name<testing::TestParamInfo<BadPcdFile>>);

TEST(ReadPcd, CheckedInSamplesAgree)
{
    // The same organized scan stored three ways (tests/data/good); see make_pcd_scan above.
    const auto dir = test::data_dir() / "good";
    const ScanCloud ascii = read_pcd(test::read_file(dir / "organized_ascii.pcd"), "a.pcd");
    const ScanCloud binary = read_pcd(test::read_file(dir / "organized_binary.pcd"), "b.pcd");
    const ScanCloud compressed =
        read_pcd(test::read_file(dir / "organized_compressed.pcd"), "c.pcd");
    EXPECT_GT(ascii.line_count(), 1u);
    EXPECT_TRUE(ascii.has_colors());
    expect_same(binary, ascii);
    expect_same(compressed, ascii);
}

} // namespace
} // namespace colorsurf::io
