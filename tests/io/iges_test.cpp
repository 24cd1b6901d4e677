// SPDX-License-Identifier: MIT
// IGES 5.3 writer: the fixed-column records, the pointers between the sections, and the data
// read back from our own Parameter Data (SPEC §1). OpenCASCADE's view is occt_iges_test.cpp.
#include "colorsurf/core/error.h"
#include "colorsurf/io/iges.h"
#include "colorsurf/io/io.h"
#include "support/test_util.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace colorsurf
{
namespace iges_test
{

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// A file split into its records, with the checks every IGES file must pass on the way.
struct IgesFile
{
    std::map<char, std::vector<std::string>> sections; // letter -> records (80 columns)
    std::string text;
};

IgesFile parse_records(const std::string& text)
{
    IgesFile f;
    f.text = text;
    const std::string order = "SGDPT";
    std::size_t at = 0, section = 0;
    std::size_t line_no = 0;
    while (at < text.size())
    {
        const std::size_t nl = text.find('\n', at);
        EXPECT_NE(nl, std::string::npos) << "the last record ends with a newline";
        const std::string record = text.substr(at, nl - at);
        at = nl == std::string::npos ? text.size() : nl + 1;
        ++line_no;
        EXPECT_EQ(record.size(), 80u) << "line " << line_no << ": '" << record << "'";
        if (record.size() != 80)
            continue;
        const char letter = record[72];
        const std::size_t k = order.find(letter);
        EXPECT_NE(k, std::string::npos) << "line " << line_no << ": section letter " << letter;
        EXPECT_GE(k, section) << "line " << line_no << ": sections in S G D P T order";
        section = std::max(section, k);
        auto& records = f.sections[letter];
        EXPECT_EQ(record.substr(73),
                  std::string(7 - std::to_string(records.size() + 1).size(), ' ') +
                      std::to_string(records.size() + 1))
            << "line " << line_no << ": sequence numbers from 1, right-justified";
        records.push_back(record);
    }
    return f;
}

long field(const std::string& record, int k) // 8-column field k (0-based) of a D record
{
    std::string s = record.substr(8 * static_cast<std::size_t>(k), 8);
    s.erase(0, s.find_first_not_of(' '));
    return s.empty() ? 0 : std::stol(s);
}

struct Entry
{
    int type = 0;
    long param = 0, lines = 0, color = 0, form = 0;
    std::string status;
    std::size_t de = 0; // its first D record's number
};

// The D entries, checked against the P section they point into.
std::vector<Entry> entries_of(const IgesFile& f)
{
    std::vector<Entry> out;
    const auto& d = f.sections.at('D');
    EXPECT_EQ(d.size() % 2, 0u);
    for (std::size_t i = 0; i + 1 < d.size(); i += 2)
    {
        Entry e;
        e.type = static_cast<int>(field(d[i], 0));
        e.param = field(d[i], 1);
        e.status = d[i].substr(64, 8);
        EXPECT_EQ(field(d[i + 1], 0), e.type) << "both D records name the type";
        e.color = field(d[i + 1], 2);
        e.lines = field(d[i + 1], 3);
        e.form = field(d[i + 1], 4);
        e.de = i + 1;
        out.push_back(e);
    }
    return out;
}

// The parameters of the entity whose D entry is `e`: the tokens of its P records.
std::vector<std::string> params_of(const IgesFile& f, const Entry& e)
{
    const auto& p = f.sections.at('P');
    std::string data;
    for (long k = e.param; k < e.param + e.lines; ++k)
    {
        const std::string& r = p.at(static_cast<std::size_t>(k - 1));
        std::string chunk = r.substr(0, 64);
        chunk.erase(chunk.find_last_not_of(' ') + 1);
        data += chunk;
    }
    std::vector<std::string> tokens;
    std::string token;
    for (const char c : data)
    {
        if (c == ',' || c == ';')
        {
            tokens.push_back(token);
            token.clear();
            if (c == ';')
                break;
        }
        else
            token += c;
    }
    EXPECT_TRUE(token.empty()) << "the parameters end with ';'";
    return tokens;
}

double real_of(const std::string& token)
{
    double v = 0;
    const auto [p, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
    EXPECT_TRUE(ec == std::errc() && p == token.data() + token.size()) << token;
    EXPECT_NE(token.find('.'), std::string::npos) << token << ": an IGES real has its point";
    return v;
}

long int_of(const std::string& token)
{
    return std::stol(token);
}

// Every structural promise: record widths, letters and sequences (in parse_records), T counts,
// P records naming their D entry in columns 66-72 and a blank column 65, D entries naming the
// first P record and the count of their records, the first parameter = the entity type.
void check_structure(const IgesFile& f)
{
    ASSERT_EQ(f.sections.count('T'), 1u);
    const std::string& t = f.sections.at('T').at(0);
    const auto count = [&](char letter)
    { return f.sections.count(letter) ? f.sections.at(letter).size() : 0u; };
    auto expect_count = [&](std::size_t at, char letter)
    {
        EXPECT_EQ(t[at], letter);
        EXPECT_EQ(std::stoul(t.substr(at + 1, 7)), count(letter)) << letter << " count in T";
    };
    expect_count(0, 'S');
    expect_count(8, 'G');
    expect_count(16, 'D');
    expect_count(24, 'P');
    const auto entries = entries_of(f);
    const auto& p = f.sections.at('P');
    std::vector<std::size_t> owner(p.size(), 0);
    for (std::size_t k = 0; k < p.size(); ++k)
    {
        EXPECT_EQ(p[k][64], ' ') << "P record " << k + 1 << ": column 65 blank";
        owner[k] = std::stoul(p[k].substr(65, 7));
        EXPECT_EQ(owner[k] % 2, 1u) << "P record " << k + 1 << " points at a first D record";
    }
    long next = 1;
    for (const Entry& e : entries)
    {
        EXPECT_EQ(e.param, next) << "entity at D" << e.de << ": its data follow the one before";
        ASSERT_GE(e.lines, 1);
        for (long k = e.param; k < e.param + e.lines; ++k)
            EXPECT_EQ(owner.at(static_cast<std::size_t>(k - 1)), e.de)
                << "P record " << k << " belongs to D" << e.de;
        next = e.param + e.lines;
        const auto tokens = params_of(f, e);
        ASSERT_FALSE(tokens.empty());
        EXPECT_EQ(int_of(tokens[0]), e.type);
        if (e.color < 0)
        {
            const std::size_t target = static_cast<std::size_t>(-e.color);
            ASSERT_LE(target, 2 * entries.size());
            EXPECT_EQ(entries[(target - 1) / 2].type, 314) << "a color pointer names a 314";
            EXPECT_EQ(target % 2, 1u);
        }
    }
    EXPECT_EQ(static_cast<std::size_t>(next - 1), p.size()) << "every P record is owned";
}

IgesFile write_and_parse(const io::GeometryView& g, const test::TempDir& dir,
                         const char* name = "t.igs")
{
    const auto path = dir / name;
    io::write(g, path);
    return parse_records(test::read_file(path));
}

ScanCloud colored_points(std::size_t n, std::size_t distinct)
{
    ScanCloud c;
    for (std::size_t i = 0; i < n; ++i)
    {
        c.positions.emplace_back(0.5f * float(i), -1.25f * float(i % 7), 1e-3f * float(i));
        const std::size_t k = i % distinct;
        c.colors.push_back(
            {std::uint8_t(k * 37 % 256), std::uint8_t(k * 11 % 256), std::uint8_t(255 - k % 256)});
    }
    c.line_offsets = {0, std::uint32_t(n)};
    return c;
}

BSplineCurve cubic_curve()
{
    BSplineCurve c;
    c.degree = 3;
    c.knots = {0, 0, 0, 0, 0.3, 0.7, 1, 1, 1, 1};
    c.control = {{0, 0, 0},        {1.0 / 3, 2, 0.1}, {2, 2.5, -0.2},
                 {3, 1.1e-7, 0.5}, {4, -1, 0.3},      {5, 0.123456789012345678, 1}};
    c.color = Rgb8{200, 10, 30};
    return c;
}

BSplineSurface rational_surface()
{
    BSplineSurface s;
    s.degree_u = 2;
    s.degree_v = 3;
    s.count_u = 4;
    s.count_v = 5;
    s.knots_u = {0, 0, 0, 0.5, 1, 1, 1};
    s.knots_v = {-1, -1, -1, -1, 0.25, 2, 2, 2, 2};
    for (std::size_t i = 0; i < s.count_u; ++i)
        for (std::size_t j = 0; j < s.count_v; ++j)
        {
            s.control.emplace_back(double(i) / 3.0, double(j) * 1.1, std::sin(double(i + 2 * j)));
            s.weights.push_back(1.0 + 0.1 * double(i) + 0.01 * double(j));
        }
    return s;
}

TEST(IgesWriter, EveryRecordHasTheFixedColumnsAndEveryPointerItsTarget)
{
    const test::TempDir dir;
    const ScanCloud cloud = colored_points(40, 5);
    BSplineCurve long_curve; // many control points: data wrap over many P records
    long_curve.knots = {0, 0, 0, 0};
    for (int k = 0; k < 46; ++k)
    {
        long_curve.control.push_back({6.0 + k, std::sqrt(2.0) * k, -1.0 / (k + 3)});
        if (k >= 4)
            long_curve.knots.push_back((k - 3) / 43.0);
    }
    long_curve.knots.insert(long_curve.knots.end(), {1, 1, 1, 1});
    const std::vector<BSplineCurve> curves{cubic_curve(), long_curve};
    const std::vector<BSplineSurface> surfaces{rational_surface()};
    const IgesFile f = write_and_parse(io::GeometryView(cloud, {}, curves, surfaces), dir);
    check_structure(f);
    const auto entries = entries_of(f);
    std::map<int, int> types;
    for (const Entry& e : entries)
        ++types[e.type];
    EXPECT_EQ(types[116], 40);
    EXPECT_EQ(types[126], 2);
    EXPECT_EQ(types[128], 1);
    EXPECT_EQ(types[314], 6); // 5 point colors and the curves' one
    for (const Entry& e : entries)
        EXPECT_EQ(e.status, e.type == 314 ? "00000200" : "00000000");
    EXPECT_GT(entries[std::size_t(types[314] + 41)].lines, 5) << "the long curve wraps";
}

TEST(IgesWriter, TheGlobalSectionHoldsUnitsScaleVersionAndAReproducibleDate)
{
    const test::TempDir dir;
    const ScanCloud cloud = colored_points(3, 1);
    ::setenv("SOURCE_DATE_EPOCH", "1700000000", 1); // 2023-11-14 22:13:20 UTC
    const IgesFile a = write_and_parse(io::GeometryView(cloud), dir, "a.igs");
    const IgesFile b = write_and_parse(io::GeometryView(cloud), dir, "a.igs");
    ::unsetenv("SOURCE_DATE_EPOCH");
    EXPECT_EQ(a.text, b.text) << "the same input gives the same bytes";
    std::string global;
    for (const std::string& r : a.sections.at('G'))
        global += r.substr(0, 72);
    ASSERT_TRUE(global.starts_with("1H,,1H;,")) << global;
    // Split on ',' outside Hollerith strings.
    std::vector<std::string> fields;
    std::string token;
    for (std::size_t i = 8; i < global.size(); ++i)
    {
        const char c = global[i];
        if (token.empty() || token.find('H') == std::string::npos)
        {
            const auto h =
                token.empty() ? std::string::npos : token.find_first_not_of("0123456789");
            if (c == 'H' && h == std::string::npos && !token.empty())
            {
                const std::size_t n = std::stoul(token);
                token += global.substr(i, n + 1);
                i += n;
                continue;
            }
        }
        if (c == ',' || c == ';')
        {
            fields.push_back(token);
            token.clear();
            if (c == ';')
                break;
        }
        else
            token += c;
    }
    ASSERT_EQ(fields.size(), 23u) << global; // fields 3..25
    EXPECT_EQ(fields[1], "5Ha.igs") << "the file name";
    EXPECT_EQ(fields[10], "1.") << "model space scale";
    EXPECT_EQ(fields[11], "2") << "units flag: millimetres";
    EXPECT_EQ(fields[12], "2HMM");
    EXPECT_EQ(fields[15], "15H20231114.221320");
    EXPECT_EQ(fields[20], "11") << "IGES 5.3";
    EXPECT_EQ(fields[22], "15H20231114.221320");
    EXPECT_GT(real_of(fields[17]), 0.0) << "max coordinate";
}

TEST(IgesWriter, CurveAndSurfaceParametersReadBackToFullPrecision)
{
    const test::TempDir dir;
    const ScanCloud none;
    const std::vector<BSplineCurve> curves{cubic_curve()};
    const std::vector<BSplineSurface> surfaces{rational_surface()};
    const IgesFile f = write_and_parse(io::GeometryView(none, {}, curves, surfaces), dir);
    check_structure(f);
    const auto entries = entries_of(f);
    ASSERT_EQ(entries.size(), 3u); // the curve's color, the curve, the surface

    const BSplineCurve& c = curves[0];
    auto t = params_of(f, entries[1]);
    ASSERT_EQ(int_of(t[0]), 126);
    ASSERT_EQ(int_of(t[1]), 5); // K = control points - 1
    EXPECT_EQ(int_of(t[2]), 3); // M = degree
    EXPECT_EQ(int_of(t[3]), 0) << "not planar";
    EXPECT_EQ(int_of(t[4]), 0) << "open";
    EXPECT_EQ(int_of(t[5]), 1) << "polynomial";
    EXPECT_EQ(int_of(t[6]), 0) << "not periodic";
    std::size_t k = 7;
    for (const double u : c.knots)
        EXPECT_EQ(real_of(t[k++]), u);
    for (std::size_t i = 0; i < c.control.size(); ++i)
        EXPECT_EQ(real_of(t[k++]), 1.0) << "weight " << i;
    for (const Vec3d& p : c.control)
        for (int a = 0; a < 3; ++a)
            EXPECT_EQ(real_of(t[k++]), p[a]);
    EXPECT_EQ(real_of(t[k++]), 0.0);
    EXPECT_EQ(real_of(t[k++]), 1.0);
    k += 3; // the normal
    EXPECT_EQ(k, t.size());
    EXPECT_EQ(entries[1].color, -1) << "the curve's color is the first definition";
    const auto cc = params_of(f, entries[0]);
    EXPECT_EQ(std::lround(real_of(cc[1]) * 2.55), 200);
    EXPECT_EQ(std::lround(real_of(cc[2]) * 2.55), 10);
    EXPECT_EQ(std::lround(real_of(cc[3]) * 2.55), 30);

    const BSplineSurface& s = surfaces[0];
    t = params_of(f, entries[2]);
    ASSERT_EQ(int_of(t[0]), 128);
    EXPECT_EQ(int_of(t[1]), 3); // K1 = count_u - 1
    EXPECT_EQ(int_of(t[2]), 4); // K2 = count_v - 1
    EXPECT_EQ(int_of(t[3]), 2);
    EXPECT_EQ(int_of(t[4]), 3);
    EXPECT_EQ(int_of(t[5]), 0);
    EXPECT_EQ(int_of(t[6]), 0);
    EXPECT_EQ(int_of(t[7]), 0) << "rational";
    k = 10;
    for (const double u : s.knots_u)
        EXPECT_EQ(real_of(t[k++]), u);
    for (const double v : s.knots_v)
        EXPECT_EQ(real_of(t[k++]), v);
    // IGES order: the first (u) index runs fastest.
    for (std::size_t j = 0; j < s.count_v; ++j)
        for (std::size_t i = 0; i < s.count_u; ++i)
            EXPECT_EQ(real_of(t[k++]), s.weights[i * s.count_v + j]) << i << "," << j;
    for (std::size_t j = 0; j < s.count_v; ++j)
        for (std::size_t i = 0; i < s.count_u; ++i)
            for (int a = 0; a < 3; ++a)
                EXPECT_EQ(real_of(t[k++]), s.at(i, j)[a]) << i << "," << j;
    EXPECT_EQ(real_of(t[k++]), 0.0);
    EXPECT_EQ(real_of(t[k++]), 1.0);
    EXPECT_EQ(real_of(t[k++]), -1.0);
    EXPECT_EQ(real_of(t[k++]), 2.0);
    EXPECT_EQ(k, t.size());
}

TEST(IgesWriter, PlanarAndClosedFlagsAreSetHonestly)
{
    const test::TempDir dir;
    // A closed planar square of degree 1 in the plane z = 2.
    BSplineCurve square{.degree = 1,
                        .knots = {0, 0, 1, 2, 3, 4, 4},
                        .control = {{0, 0, 2}, {1, 0, 2}, {1, 1, 2}, {0, 1, 2}, {0, 0, 2}}};
    const std::vector<BSplineCurve> curves{square};
    const ScanCloud none;
    const IgesFile f = write_and_parse(io::GeometryView(none, {}, curves), dir);
    const auto t = params_of(f, entries_of(f).at(0));
    EXPECT_EQ(int_of(t[3]), 1) << "planar";
    EXPECT_EQ(int_of(t[4]), 1) << "closed";
    const std::size_t n = t.size();
    EXPECT_EQ(std::abs(real_of(t[n - 1])), 1.0) << "unit normal along z";
    EXPECT_EQ(real_of(t[n - 3]), 0.0);
    EXPECT_EQ(real_of(t[n - 2]), 0.0);
}

TEST(IgesWriter, ColorsAreDefinedOnceEach)
{
    const test::TempDir dir;
    const ScanCloud cloud = colored_points(500, 7);
    const IgesFile f = write_and_parse(io::GeometryView(cloud), dir);
    check_structure(f);
    const auto entries = entries_of(f);
    std::map<std::size_t, Rgb8> defined; // DE -> color
    for (const Entry& e : entries)
        if (e.type == 314)
        {
            const auto t = params_of(f, e);
            defined[e.de] = {std::uint8_t(std::lround(real_of(t[1]) * 2.55)),
                             std::uint8_t(std::lround(real_of(t[2]) * 2.55)),
                             std::uint8_t(std::lround(real_of(t[3]) * 2.55))};
        }
    EXPECT_EQ(defined.size(), 7u);
    std::size_t point = 0;
    for (const Entry& e : entries)
        if (e.type == 116)
        {
            ASSERT_LT(e.color, 0);
            EXPECT_EQ(defined.at(std::size_t(-e.color)), cloud.colors[point]) << point;
            const auto t = params_of(f, e);
            for (int a = 0; a < 3; ++a)
                EXPECT_EQ(real_of(t[std::size_t(1 + a)]), double(cloud.positions[point][a]));
            ++point;
        }
    EXPECT_EQ(point, cloud.size());
}

TEST(IgesWriter, ManyColorsAreQuantisedToAtMostTheLimit)
{
    const test::TempDir dir;
    ScanCloud cloud;
    for (unsigned i = 0; i < 9000; ++i)
    {
        cloud.positions.emplace_back(float(i), 0.f, 0.f);
        cloud.colors.push_back({std::uint8_t(i % 256), std::uint8_t(i / 256 * 7), 99});
    }
    cloud.line_offsets = {0, 9000};
    const IgesFile f = write_and_parse(io::GeometryView(cloud), dir);
    check_structure(f);
    const auto entries = entries_of(f);
    std::map<std::size_t, std::array<double, 3>> defined;
    for (const Entry& e : entries)
        if (e.type == 314)
        {
            const auto t = params_of(f, e);
            defined[e.de] = {real_of(t[1]) * 2.55, real_of(t[2]) * 2.55, real_of(t[3]) * 2.55};
        }
    EXPECT_LE(defined.size(), io::kIgesMaxColors);
    EXPECT_GT(defined.size(), 1000u);
    std::size_t point = 0;
    double worst = 0;
    for (const Entry& e : entries)
        if (e.type == 116)
        {
            const auto& c = defined.at(std::size_t(-e.color));
            const Rgb8 o = cloud.colors[point++];
            worst =
                std::max({worst, std::abs(c[0] - o.r), std::abs(c[1] - o.g), std::abs(c[2] - o.b)});
        }
    // 128 x 35 colors at 7 bits are still too many: 6 bits, half a step of 63 levels.
    EXPECT_LE(worst, 255.0 / 63 / 2 + 0.6);
    EXPECT_GT(worst, 0.0) << "quantised";
}

TEST(IgesWriter, AMeshIsOneBilinearPatchPerTriangleWithItsMeanColor)
{
    const test::TempDir dir;
    ScanCloud cloud;
    cloud.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 1}};
    cloud.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}};
    cloud.line_offsets = {0, 4};
    const std::vector<Face> faces{{0, 1, 2}, {1, 3, 2}};
    const IgesFile f = write_and_parse(io::GeometryView(cloud, faces), dir);
    check_structure(f);
    const auto entries = entries_of(f);
    std::vector<Entry> patches;
    for (const Entry& e : entries)
        if (e.type == 128)
            patches.push_back(e);
        else
            EXPECT_EQ(e.type, 314) << "no points for a mesh's vertices";
    ASSERT_EQ(patches.size(), 2u);
    const auto t = params_of(f, patches[1]);
    ASSERT_EQ(t.size(), 10u + 8 + 4 + 12 + 4);
    for (int k = 1; k <= 4; ++k)
        EXPECT_EQ(int_of(t[std::size_t(k)]), 1) << "degree 1 x 1, 2 x 2 control points";
    const std::array<Vec3d, 4> corners{
        cloud.positions[1].cast<double>(), cloud.positions[3].cast<double>(),
        cloud.positions[2].cast<double>(), cloud.positions[2].cast<double>()};
    for (std::size_t c = 0; c < 4; ++c)
        for (int a = 0; a < 3; ++a)
            EXPECT_EQ(real_of(t[22 + 3 * c + std::size_t(a)]), corners[c][a]);
    const auto color = params_of(f, entries.at(std::size_t((-patches[1].color - 1) / 2)));
    EXPECT_NEAR(real_of(color[1]), 100.0 * 85 / 255, 1e-9);  // (0 + 255 + 0) / 3
    EXPECT_NEAR(real_of(color[2]), 100.0 * 170 / 255, 1e-9); // (255 + 255 + 0) / 3
    EXPECT_NEAR(real_of(color[3]), 100.0 * 170 / 255, 1e-9);
}

TEST(IgesWriter, InvalidGeometryIsAnErrorAndLeavesNoFile)
{
    const test::TempDir dir;
    const ScanCloud none;
    BSplineCurve bad = cubic_curve();
    bad.knots[4] = 0.9; // decreasing
    std::vector<BSplineCurve> curves{bad};
    const auto path = dir / "bad.igs";
    EXPECT_THAT([&] { io::write(io::GeometryView(none, {}, curves), path); },
                ThrowsMessage<InvalidInput>(HasSubstr("knot 5")));
    EXPECT_FALSE(std::filesystem::exists(path));
    curves[0] = cubic_curve();
    curves[0].control[2].y() = std::nan("");
    EXPECT_THROW(io::write(io::GeometryView(none, {}, curves), path), InvalidInput);
    EXPECT_FALSE(std::filesystem::exists(path));
    // Straight to the writer, past io::write's checks: it checks too, and writes nothing.
    ScanCloud cloud = colored_points(3, 1);
    cloud.positions[1].x() = std::numeric_limits<float>::infinity();
    {
        io::AtomicWriter out(path);
        EXPECT_THROW(io::write_iges(io::GeometryView(cloud), out), InvalidInput);
    }
    EXPECT_FALSE(std::filesystem::exists(path));
    for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
        ADD_FAILURE() << "left behind: " << entry.path();
}

} // namespace iges_test
} // namespace colorsurf
