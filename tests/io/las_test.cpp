// SPDX-License-Identifier: MIT
// Tests of io/las.h: round trips of every written point format, headers of LAS 1.2/1.3/1.4
// built byte by byte, scan lines from the scan bits, bad files, LAZ, and CloudCompare.
#include "colorsurf/core/error.h"
#include "colorsurf/io/io.h"
#include "colorsurf/io/las.h"
#include "support/test_util.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace colorsurf::io
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

// ---- a LAS file built byte by byte, independently of the writer ----------------------------

constexpr std::uint32_t kMinRecord[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

template <class T>
void put(std::string& s, std::size_t at, T v)
{
    std::memcpy(s.data() + at, &v, sizeof v);
}

struct RawPoint
{
    std::int32_t x = 0, y = 0, z = 0;
    std::uint16_t intensity = 0;
    bool direction = false, edge = false;
    std::uint8_t classification = 0;
    int angle = 0; ///< the stored value: degrees (formats 0-5) or 0.006-degree steps (6-10)
    double gps = 0.0;
    std::uint16_t r = 0, g = 0, b = 0;
};

struct RawLas
{
    int minor = 2;
    int format = 0;
    std::uint32_t extra_bytes = 0; ///< per record, after the format's own
    std::uint32_t vlr_payload = 0; ///< one VLR of this many bytes when > 0
    double scale[3] = {0.01, 0.01, 0.01};
    double offset[3] = {1000, 2000, 30};
    bool legacy_count = true; ///< 1.4: also fill the 32-bit count
    std::vector<RawPoint> points;

    std::size_t header_size() const { return minor <= 2 ? 227 : minor == 3 ? 235 : 375; }
    std::uint32_t record() const { return kMinRecord[format] + extra_bytes; }

    std::string bytes() const
    {
        const std::size_t header = header_size();
        const std::size_t vlr = vlr_payload > 0 ? 54 + vlr_payload : 0;
        const std::size_t offset_to_points = header + vlr;
        std::string s(offset_to_points + points.size() * record(), '\0');
        std::memcpy(s.data(), "LASF", 4);
        s[24] = 1;
        s[25] = static_cast<char>(minor);
        put<std::uint16_t>(s, 94, static_cast<std::uint16_t>(header));
        put<std::uint32_t>(s, 96, static_cast<std::uint32_t>(offset_to_points));
        put<std::uint32_t>(s, 100, vlr > 0 ? 1 : 0);
        s[104] = static_cast<char>(format);
        put<std::uint16_t>(s, 105, static_cast<std::uint16_t>(record()));
        const auto n = static_cast<std::uint32_t>(points.size());
        put<std::uint32_t>(s, 107, legacy_count ? n : 0);
        double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
        for (const RawPoint& p : points)
        {
            const std::int32_t q[3] = {p.x, p.y, p.z};
            for (int k = 0; k < 3; ++k)
            {
                lo[k] = std::min(lo[k], q[k] * scale[k] + offset[k]);
                hi[k] = std::max(hi[k], q[k] * scale[k] + offset[k]);
            }
        }
        for (int k = 0; k < 3; ++k)
        {
            put<double>(s, 131 + 8 * k, scale[k]);
            put<double>(s, 155 + 8 * k, offset[k]);
            put<double>(s, 179 + 16 * k, hi[k]);
            put<double>(s, 187 + 16 * k, lo[k]);
        }
        if (minor >= 4)
            put<std::uint64_t>(s, 247, n);
        if (vlr > 0)
        {
            std::memcpy(s.data() + header + 2, "someone", 7);
            put<std::uint16_t>(s, header + 20, static_cast<std::uint16_t>(vlr_payload));
            std::memset(s.data() + header + 54, 'V', vlr_payload);
        }
        for (std::size_t i = 0; i < points.size(); ++i)
        {
            const RawPoint& p = points[i];
            const std::size_t at = offset_to_points + i * record();
            put(s, at, p.x);
            put(s, at + 4, p.y);
            put(s, at + 8, p.z);
            put(s, at + 12, p.intensity);
            const unsigned bits = (p.direction ? 1u << 6 : 0u) | (p.edge ? 1u << 7 : 0u);
            std::size_t gps_at = 20, rgb_at = 0;
            if (format < 6)
            {
                s[at + 14] = static_cast<char>(1u | 1u << 3 | bits);
                s[at + 15] = static_cast<char>(p.classification);
                s[at + 16] = static_cast<char>(static_cast<signed char>(p.angle));
                rgb_at = format == 2 ? 20 : (format == 3 || format == 5) ? 28 : 0;
            }
            else
            {
                s[at + 14] = static_cast<char>(1u | 1u << 4);
                s[at + 15] = static_cast<char>(bits);
                s[at + 16] = static_cast<char>(p.classification);
                put<std::int16_t>(s, at + 18, static_cast<std::int16_t>(p.angle));
                gps_at = 22;
                rgb_at = (format == 7 || format == 8 || format == 10) ? 30 : 0;
            }
            if (format == 1 || format >= 3)
                put(s, at + gps_at, p.gps);
            if (rgb_at)
            {
                put(s, at + rgb_at, p.r);
                put(s, at + rgb_at + 2, p.g);
                put(s, at + rgb_at + 4, p.b);
            }
            std::memset(s.data() + at + kMinRecord[format], 0x5A, extra_bytes);
        }
        return s;
    }
};

std::vector<RawPoint> three_points()
{
    std::vector<RawPoint> v(3);
    v[0] = {.x = 150,
            .y = -250,
            .z = 7,
            .intensity = 1000,
            .classification = 2,
            .angle = -12,
            .gps = 412345678.123456,
            .r = 65535,
            .g = 256,
            .b = 0};
    v[1] = {.x = -40000,
            .y = 5,
            .z = 0,
            .intensity = 65535,
            .classification = 5,
            .angle = 30,
            .gps = 412345678.123466,
            .r = 32768,
            .g = 0,
            .b = 65280};
    v[2] = {.x = 1,
            .y = 2,
            .z = -3,
            .intensity = 0,
            .classification = 0,
            .angle = 0,
            .gps = 412345678.123476,
            .r = 0,
            .g = 512,
            .b = 1024};
    return v;
}

bool has_gps(int format)
{
    return format == 1 || format >= 3;
}
bool has_rgb(int format)
{
    return format == 2 || format == 3 || format == 5 || format == 7 || format == 8 || format == 10;
}

TEST(ReadLas, HandBuiltFilesOfEveryVersionAndPointFormat)
{
    for (const int minor : {2, 3, 4})
        for (int format = 0; format <= 10; ++format)
        {
            RawLas raw{.minor = minor,
                       .format = format,
                       .extra_bytes = format % 3 == 0 ? 7u : 0u,
                       .vlr_payload = format % 2 == 0 ? 10u : 0u,
                       .legacy_count = format < 6 || minor < 4};
            raw.points = three_points();
            if (format >= 6)
                for (RawPoint& p : raw.points)
                    p.angle *= 500; // in 0.006-degree steps: 3 degrees each
            const std::string bytes = raw.bytes();
            SCOPED_TRACE("LAS 1." + std::to_string(minor) + " format " + std::to_string(format));
            LasInfo info;
            Diagnostics d;
            const ScanCloud c = read_las(bytes, "hand.las", {}, &d, &info);
            EXPECT_EQ(d.warning_count, 0u);
            EXPECT_EQ(info.version_minor, minor);
            EXPECT_EQ(info.point_format, format);
            EXPECT_EQ(info.record_length, raw.record());
            EXPECT_EQ(info.points, 3u);
            ASSERT_EQ(c.size(), 3u);
            validate(c);
            // World coordinates: integer x scale + offset, in double; the offset is the origin
            // (the points lie near it), so the local floats are integer x scale, rounded once.
            EXPECT_EQ(c.origin, Vec3d(1000, 2000, 30));
            for (std::size_t i = 0; i < 3; ++i)
            {
                const RawPoint& p = raw.points[i];
                EXPECT_EQ(c.positions[i],
                          Vec3f(static_cast<float>(p.x * 0.01), static_cast<float>(p.y * 0.01),
                                static_cast<float>(p.z * 0.01)))
                    << i;
            }
            EXPECT_EQ(c.intensity, (std::vector<float>{1000, 65535, 0}));
            EXPECT_EQ(c.classification, (std::vector<std::uint8_t>{2, 5, 0}));
            const float step = format >= 6 ? 500 * 0.006f : 1.0f;
            ASSERT_EQ(c.scan_angle.size(), 3u);
            EXPECT_NEAR(c.scan_angle[0], -12 * step, 1e-4);
            EXPECT_NEAR(c.scan_angle[1], 30 * step, 1e-4);
            EXPECT_EQ(c.scan_angle[2], 0.0f);
            if (has_gps(format))
                EXPECT_EQ(c.gps_time, (std::vector<double>{412345678.123456, 412345678.123466,
                                                           412345678.123476}));
            else
                EXPECT_TRUE(c.gps_time.empty());
            if (has_rgb(format))
                EXPECT_EQ(c.colors, (std::vector<Rgb8>{{255, 1, 0}, {128, 0, 255}, {0, 2, 4}}));
            else
                EXPECT_TRUE(c.colors.empty());
            EXPECT_EQ(c.line_count(), 1u); // no scan bits: unorganized
        }
}

TEST(ReadLas, EightBitColorsAreTakenAsTheyAre)
{
    RawLas raw{.format = 2};
    raw.points = three_points();
    raw.points[0].r = 255;
    raw.points[0].g = 17;
    raw.points[1].r = 128;
    raw.points[1].b = 200;
    raw.points[2].g = 2;
    raw.points[2].b = 4;
    const ScanCloud c = read_las(raw.bytes(), "eight.las");
    EXPECT_EQ(c.colors, (std::vector<Rgb8>{{255, 17, 0}, {128, 0, 200}, {0, 2, 4}}));
}

TEST(ReadLas, ScanLinesComeFromTheDirectionFlagOrElseTheEdgeBit)
{
    // Directions 0 0 1 1 1 0: lines {0,1} {2,3,4} {5}; the edge bits are then not used.
    RawLas raw{.format = 1};
    const bool dir[] = {false, false, true, true, true, false};
    for (int i = 0; i < 6; ++i)
        raw.points.push_back({.x = i, .direction = dir[i], .edge = i == 0});
    EXPECT_EQ(read_las(raw.bytes(), "dir.las").line_offsets,
              (std::vector<std::uint32_t>{0, 2, 5, 6}));
    // One direction throughout: a line ends at each edge-of-flight-line point.
    for (int i = 0; i < 6; ++i)
    {
        raw.points[i].direction = true;
        raw.points[i].edge = i == 2 || i == 3 || i == 5;
    }
    EXPECT_EQ(read_las(raw.bytes(), "edge.las").line_offsets,
              (std::vector<std::uint32_t>{0, 3, 4, 6}));
    // Neither: one line.
    for (RawPoint& p : raw.points)
        p.edge = false;
    EXPECT_EQ(read_las(raw.bytes(), "none.las").line_offsets, (std::vector<std::uint32_t>{0, 6}));
}

TEST(ReadLas, TheCheckedInLas14FileHasTwoScanLines)
{
    // Made by a separate script from the LAS 1.4 R15 tables: format 7, legacy counts 0.
    Diagnostics d;
    const ScanCloud c =
        io::read_scan(test::data_dir() / "good" / "las14_format7_two_lines.las", {}, &d);
    EXPECT_EQ(d.warning_count, 0u);
    EXPECT_EQ(c.line_offsets, (std::vector<std::uint32_t>{0, 3, 5}));
    EXPECT_EQ(c.origin, Vec3d(300000, 5000000, 100));
    EXPECT_EQ(c.positions[1], Vec3f(1, 0, 0));
    EXPECT_EQ(c.positions[4], Vec3f(1, 1, 0));
    EXPECT_EQ(c.colors, (std::vector<Rgb8>{
                            {255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {10, 20, 30}, {40, 50, 60}}));
    EXPECT_EQ(c.intensity, (std::vector<float>{100, 200, 300, 400, 500}));
    EXPECT_EQ(c.classification, (std::vector<std::uint8_t>{2, 2, 2, 6, 6}));
    EXPECT_EQ(c.gps_time,
              (std::vector<double>{1e9 + 0.5, 1e9 + 0.6, 1e9 + 0.7, 1e9 + 0.8, 1e9 + 0.9}));
    ASSERT_EQ(c.scan_angle.size(), 5u);
    EXPECT_FLOAT_EQ(c.scan_angle[0], 6.0f);
    EXPECT_FLOAT_EQ(c.scan_angle[4], -6.0f);
}

TEST(ReadLas, Las14ReadsThe64BitCountWhenTheLegacyOneIsZero)
{
    RawLas raw{.minor = 4, .format = 7, .legacy_count = false};
    raw.points = three_points();
    EXPECT_EQ(read_las(raw.bytes(), "v14.las").size(), 3u);
}

TEST(ReadLas, LargeCoordinatesAreShiftedToTheHeaderOffset)
{
    RawLas raw{.format = 0, .scale = {0.001, 0.001, 0.001}, .offset = {512000, 4123000, 80}};
    raw.points = three_points();
    const ScanCloud c = read_las(raw.bytes(), "utm.las");
    EXPECT_EQ(c.origin, Vec3d(512000, 4123000, 80));
    EXPECT_EQ(c.positions[0], Vec3f(float(150 * 0.001), float(-250 * 0.001), float(7 * 0.001)));
    const ScanCloud unshifted =
        read_las(raw.bytes(), "utm.las", {.shift_large_coordinates = false});
    EXPECT_EQ(unshifted.origin, Vec3d::Zero());
    EXPECT_NEAR(unshifted.positions[0].x(), 512000.15, 0.05);
}

// ---- bad files --------------------------------------------------------------------------

void expect_parse_error(const std::string& bytes, const std::string& what)
{
    const test::TempDir dir;
    const auto path = dir / "bad.las";
    test::write_file(path, bytes);
    EXPECT_THAT([&] { (void)io::read(path); },
                ThrowsMessage<ParseError>(testing::AllOf(HasSubstr("bad.las"), HasSubstr(what))))
        << what;
}

TEST(ReadLas, BadFilesAreParseErrorsNamingTheFileAndTheField)
{
    RawLas raw{.format = 3};
    raw.points = three_points();
    const std::string good = raw.bytes();
    ASSERT_NO_THROW((void)read_las(good, "good.las"));

    expect_parse_error("LASX" + good.substr(4), "does not start with the signature");
    expect_parse_error(good.substr(0, 100), "header cut short: the file has 100 bytes");
    // Truncated in the points: the count claims more than the file holds.
    expect_parse_error(good.substr(0, good.size() - 5),
                       "3 points of 34 bytes from byte 227 need 102 bytes, the file has 97");
    std::string s = good;
    put<std::uint32_t>(s, 107, 4000000000u);
    expect_parse_error(s, "4000000000 points of 34 bytes");
    s = good;
    put<std::uint32_t>(s, 96, 1u << 30);
    expect_parse_error(s, "offset to point data 1073741824 (byte 96) is beyond the file");
    s = good;
    put<std::uint32_t>(s, 96, 100);
    expect_parse_error(s, "offset to point data 100 (byte 96) lies inside");
    s = good;
    put<std::uint16_t>(s, 105, 20);
    expect_parse_error(s, "point record length 20 (byte 105) is less than the 34 bytes of "
                          "point format 3");
    s = good;
    put<std::uint16_t>(s, 94, 200);
    expect_parse_error(s, "header size 200 (byte 94) is less than the 227 bytes");
    s = good;
    s[104] = 11;
    expect_parse_error(s, "point data format 11 (byte 104) is not one of 0-10");
    s = good;
    put<double>(s, 139, 0.0);
    expect_parse_error(s, "Y scale factor 0 (byte 139)");
    s = good;
    s[24] = 2;
    expect_parse_error(s, "LAS version 2.2");
    // A 1.4 header must have its 375 bytes.
    RawLas v14{.minor = 4, .format = 6};
    v14.points = three_points();
    s = v14.bytes();
    put<std::uint16_t>(s, 94, 235);
    expect_parse_error(s, "header size 235 (byte 94) is less than the 375 bytes of a LAS 1.4");
}

TEST(ReadLas, LenientReadingKeepsTheCompletePointsOfATruncatedFile)
{
    RawLas raw{.format = 1};
    raw.points = three_points();
    const std::string bytes = raw.bytes();
    Diagnostics d;
    const ScanCloud c =
        read_las(bytes.substr(0, bytes.size() - 1), "cut.las", {.lenient = true}, &d);
    EXPECT_EQ(c.size(), 2u);
    EXPECT_EQ(d.skipped, 1u);
}

TEST(ReadLas, LazIsRefusedWithHowToDecompressIt)
{
    RawLas raw{.format = 3};
    raw.points = three_points();
    std::string s = raw.bytes();
    s[104] = static_cast<char>(3 | 0x80); // LASzip's compressed-format bit
    expect_parse_error(s, "LAZ (compressed LAS) is not supported: decompress it first");
    // A LASzip VLR says so too.
    raw.vlr_payload = 34;
    s = raw.bytes();
    std::memcpy(s.data() + 227 + 2, "laszip encoded\0\0", 16);
    expect_parse_error(s, "las2las");
    EXPECT_THAT([] { (void)io::read("scan.laz"); },
                ThrowsMessage<InvalidInput>(HasSubstr("pdal translate")));
}

// ---- round trips ------------------------------------------------------------------------

// A survey-like scan: far from zero, lines of varied length (a single-point one too), every
// channel LAS holds.
ScanCloud survey_scan()
{
    std::mt19937 rng(31);
    std::uniform_real_distribution<float> coordinate(-60.0f, 60.0f);
    std::uniform_int_distribution<int> byte(0, 255), word(0, 65535), angle(-30, 30), cls(0, 31);
    ScanCloud c;
    c.origin = Vec3d(512345, 4123456, 87);
    const int sizes[] = {40, 1, 17, 64, 3, 25};
    double t = 412345678.5;
    for (const int size : sizes)
    {
        for (int i = 0; i < size; ++i)
        {
            c.positions.push_back({coordinate(rng), coordinate(rng), coordinate(rng) / 10});
            c.colors.push_back({static_cast<std::uint8_t>(byte(rng)),
                                static_cast<std::uint8_t>(byte(rng)),
                                static_cast<std::uint8_t>(byte(rng))});
            c.intensity.push_back(static_cast<float>(word(rng)));
            c.gps_time.push_back(t += 1.3e-5); // microsecond steps on ~4e8 s
            c.scan_angle.push_back(static_cast<float>(angle(rng)));
            c.classification.push_back(static_cast<std::uint8_t>(cls(rng)));
        }
        c.end_line();
    }
    c.positions[5] = {60.0f, -59.9999f, 0.0f}; // the largest coordinate
    return c;
}

// The error read_las promises for a coordinate written at `scale`: scale / 2, then rounded to
// the nearest float.
void expect_positions_within_the_bound(const ScanCloud& back, const ScanCloud& cloud, double scale)
{
    ASSERT_EQ(back.size(), cloud.size());
    EXPECT_EQ(back.origin, cloud.origin);
    float largest = 0;
    for (const Vec3f& p : cloud.positions)
        largest = std::max(largest, p.cwiseAbs().maxCoeff());
    std::size_t exact = 0, far = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
        for (int k = 0; k < 3; ++k)
        {
            const float a = cloud.positions[i][k], b = back.positions[i][k];
            const double ulp = std::nextafter(std::fabs(b), 1e30f) - std::fabs(b);
            ASSERT_LE(std::fabs(double(a) - double(b)), scale / 2 + ulp / 2)
                << "point " << i << " axis " << k;
            if (std::fabs(a) >= largest / 2)
            {
                ++far;
                exact += a == b; // finer than float there: bit for bit
            }
        }
    EXPECT_GT(far, 0u);
    EXPECT_EQ(exact, far);
}

TEST(LasRoundTrip, EveryWrittenPointFormatKeepsWhatItHolds)
{
    const ScanCloud cloud = survey_scan();
    const test::TempDir dir;
    for (const int format : {0, 1, 2, 3, 6, 7, 8})
    {
        SCOPED_TRACE("format " + std::to_string(format));
        const auto path = dir / ("f" + std::to_string(format) + ".las");
        LasInfo written;
        {
            AtomicWriter out(path);
            write_las(cloud, out, {}, {.point_format = format}, &written);
            out.commit();
        }
        EXPECT_EQ(written.point_format, format);
        EXPECT_EQ(written.version_minor, format >= 6 ? 4 : 2);
        const double scale = las_scale(cloud);
        EXPECT_EQ(written.scale, Vec3d::Constant(scale));
        // The scale the writer promises: 60 / 2^30 = 5.6e-8 rounds up to 1e-7.
        EXPECT_DOUBLE_EQ(scale, 1e-7);
        EXPECT_EQ(std::filesystem::file_size(path),
                  (format >= 6 ? 375u : 227u) + cloud.size() * kMinRecord[format]);
        LasInfo info;
        const ScanCloud back = read_las(test::read_file(path), path, {}, nullptr, &info);
        EXPECT_EQ(info.point_format, format);
        expect_positions_within_the_bound(back, cloud, scale);
        EXPECT_EQ(back.line_offsets, cloud.line_offsets);
        EXPECT_EQ(back.intensity, cloud.intensity);
        if (format < 6)
            EXPECT_EQ(back.scan_angle, cloud.scan_angle); // whole degrees
        else
            for (std::size_t i = 0; i < cloud.size(); ++i) // in steps of 0.006 degrees
                ASSERT_NEAR(back.scan_angle[i], cloud.scan_angle[i], 0.003 + 1e-5) << i;
        EXPECT_EQ(back.classification, cloud.classification);
        if (has_gps(format))
            EXPECT_EQ(back.gps_time, cloud.gps_time); // double: bit for bit
        else
            EXPECT_TRUE(back.gps_time.empty());
        if (has_rgb(format))
            EXPECT_EQ(back.colors, cloud.colors);
        else
            EXPECT_TRUE(back.colors.empty());
    }
}

TEST(LasRoundTrip, ThroughTheFormatTableTheFormatIsChosenFromTheChannels)
{
    const test::TempDir dir;
    ScanCloud cloud = survey_scan();
    auto format_of_write = [&](const ScanCloud& c)
    {
        io::write_scan(c, dir / "t.las");
        LasInfo info;
        const ScanCloud back =
            read_las(test::read_file(dir / "t.las"), "t.las", {}, nullptr, &info);
        EXPECT_EQ(back.line_offsets, c.line_offsets);
        return info.point_format;
    };
    EXPECT_EQ(format_of_write(cloud), 3);
    ScanCloud no_gps = cloud;
    no_gps.gps_time.clear();
    EXPECT_EQ(format_of_write(no_gps), 2);
    no_gps.colors.clear();
    EXPECT_EQ(format_of_write(no_gps), 0);
    ScanCloud no_colors = cloud;
    no_colors.colors.clear();
    EXPECT_EQ(format_of_write(no_colors), 1);

    // What LAS 1.2 records cannot hold makes LAS 1.4: a class above 31, a fine scan angle.
    cloud.classification[3] = 200;
    cloud.scan_angle[4] = 12.345f;
    EXPECT_EQ(format_of_write(cloud), 7);
    const ScanCloud back = io::read_scan(dir / "t.las");
    EXPECT_EQ(back.classification, cloud.classification);
    for (std::size_t i = 0; i < cloud.size(); ++i)
        ASSERT_NEAR(back.scan_angle[i], cloud.scan_angle[i], 0.003 + 1e-5) << i; // 0.006 steps
    cloud.colors.clear();
    EXPECT_EQ(format_of_write(cloud), 6);
}

TEST(LasRoundTrip, AnUnorganizedCloudStaysOneLineAndUnitIntensityIsScaled)
{
    ScanCloud c;
    c.positions = {{0.25f, 1, 2}, {3, -4, 5.5f}, {0, 0, 0}};
    c.intensity = {0.5f, 1.0f, 0.0f};
    c.end_line();
    const test::TempDir dir;
    io::write_scan(c, dir / "u.las");
    const ScanCloud back = io::read_scan(dir / "u.las");
    EXPECT_EQ(back.line_count(), 1u);
    EXPECT_EQ(back.origin, Vec3d::Zero());
    EXPECT_EQ(back.positions, c.positions); // these are exact at scale 1e-8
    EXPECT_EQ(back.intensity, (std::vector<float>{32768, 65535, 0}));
    EXPECT_TRUE(back.colors.empty());
    EXPECT_TRUE(back.gps_time.empty());
    EXPECT_TRUE(back.scan_angle.empty());

    // A scan angle LAS cannot hold (NaN) is written as 0, never as garbage.
    c.scan_angle = {std::numeric_limits<float>::quiet_NaN(), 2.0f, 0.0f};
    io::write_scan(c, dir / "nan.las");
    EXPECT_EQ(io::read_scan(dir / "nan.las").scan_angle, (std::vector<float>{0, 2, 0}));

    // An empty cloud is a valid file too.
    io::write_scan(ScanCloud{}, dir / "e.las");
    EXPECT_TRUE(io::read_scan(dir / "e.las").empty());
}

TEST(LasWrite, RefusesFormatsItDoesNotWriteAndScalesTooCoarseForTheCoordinates)
{
    const test::TempDir dir;
    const ScanCloud c = survey_scan();
    AtomicWriter out(dir / "x.las");
    EXPECT_THAT([&] { write_las(c, out, {}, {.point_format = 5}); },
                ThrowsMessage<InvalidInput>(HasSubstr("LasWriteOptions.point_format = 5")));
    EXPECT_THAT([&] { write_las(c, out, {}, {.scale = 1e-9}); },
                ThrowsMessage<InvalidInput>(HasSubstr("needs more than 32 bits")));
}

// ---- CloudCompare ------------------------------------------------------------------------

int run(const std::string& command)
{
    return std::system(command.c_str());
}

// CloudCompare's command line, on a virtual display; its log goes to `log`.
bool cloud_compare(const std::string& args, const std::filesystem::path& log)
{
    return run("QT_QPA_PLATFORM=offscreen timeout 60 CloudCompare -SILENT -AUTO_SAVE OFF " + args +
               " > '" + log.string() + "' 2>&1") == 0;
}

TEST(LasInterop, CloudCompareReadsOursAndWeReadItsLas)
{
    if (run("command -v CloudCompare > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "CloudCompare is not installed (scripts/setup.sh installs it)";
    const test::TempDir dir;
    ScanCloud cloud = survey_scan();
    cloud.gps_time.clear();
    io::write_scan(cloud, dir / "in.ply");
    // Its LAS filter comes from libLAS or PDAL; Debian 12 has neither, so its build has none.
    const bool exported = cloud_compare("-O '" + (dir / "in.ply").string() +
                                            "' -C_EXPORT_FMT LAS -SAVE_CLOUDS FILE '" +
                                            (dir / "cc.las").string() + "'",
                                        dir / "log1.txt");
    if (!exported || !std::filesystem::exists(dir / "cc.las"))
    {
        const std::string log = test::read_file(dir / "log1.txt");
        if (log.find("Unhandled format specifier (LAS)") != std::string::npos)
            GTEST_SKIP() << "this CloudCompare build has no LAS I/O (Debian 12 builds it "
                            "without libLAS and PDAL): "
                         << log.substr(log.rfind("Unhandled"), 40);
        FAIL() << "CloudCompare failed: " << log;
    }
    // Its LAS: positions to its scale, colors, the count.
    const ScanCloud theirs = io::read_scan(dir / "cc.las");
    ASSERT_EQ(theirs.size(), cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        ASSERT_LT((theirs.world(i) - cloud.world(i)).cwiseAbs().maxCoeff(), 1e-3) << i;
        ASSERT_EQ(theirs.colors[i], cloud.colors[i]) << i;
    }
    // Ours, opened by CloudCompare and saved as PLY.
    io::write_scan(cloud, dir / "ours.las");
    ASSERT_TRUE(cloud_compare("-O '" + (dir / "ours.las").string() +
                                  "' -C_EXPORT_FMT PLY -SAVE_CLOUDS FILE '" +
                                  (dir / "back.ply").string() + "'",
                              dir / "log2.txt"))
        << test::read_file(dir / "log2.txt");
    const ScanCloud back = io::read_scan(dir / "back.ply");
    ASSERT_EQ(back.size(), cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        ASSERT_LT((back.world(i) - cloud.world(i)).cwiseAbs().maxCoeff(), 1e-3) << i;
        ASSERT_EQ(back.colors[i], cloud.colors[i]) << i;
    }
}

} // namespace
} // namespace colorsurf::io
