// SPDX-License-Identifier: MIT
// DXF writer: files that ezdxf (a real DXF reader) loads and audits without an error or a
// repair, holding the entities, layers and colors we wrote (SPEC §1). The reading is done by
// tests/io/dxf_audit.py; the test is skipped only where no python3 has ezdxf.
#include "colorsurf/core/error.h"
#include "colorsurf/io/dxf.h"
#include "colorsurf/io/io.h"
#include "support/test_util.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <gtest/gtest.h>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace colorsurf
{
namespace dxf_test
{

// A python3 that has ezdxf: $COLORSURF_PYTHON, python3 on the PATH, or Debian's own (a pyenv
// python3 first on the PATH lacks the Debian package).
const std::string& python_with_ezdxf()
{
    static const std::string found = []
    {
        std::vector<std::string> candidates;
        if (const char* env = std::getenv("COLORSURF_PYTHON"); env && *env)
            candidates.push_back(env);
        candidates.push_back("python3");
        candidates.push_back("/usr/bin/python3");
        for (const std::string& p : candidates)
            if (std::system((p + " -c 'import ezdxf' >/dev/null 2>&1").c_str()) == 0)
                return p;
        return std::string();
    }();
    return found;
}

struct Audit
{
    int exit_code = -1;
    nlohmann::json result;
};

Audit audit(const std::filesystem::path& file)
{
    const auto script = test::data_dir() / ".." / "io" / "dxf_audit.py";
    const std::string command =
        python_with_ezdxf() + " '" + script.string() + "' '" + file.string() + "' 2>&1";
    Audit a;
    FILE* pipe = ::popen(command.c_str(), "r");
    if (!pipe)
        return a;
    std::string out;
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;)
        out.append(buffer, n);
    const int status = ::pclose(pipe);
    a.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    a.result = nlohmann::json::parse(out, nullptr, false);
    EXPECT_FALSE(a.result.is_discarded()) << out;
    return a;
}

#define SKIP_WITHOUT_EZDXF()                                                                       \
    if (python_with_ezdxf().empty())                                                               \
    GTEST_SKIP() << "no python3 with ezdxf (scripts/setup.sh installs python3-ezdxf)"

// The audit's promises for every file: it reads, with no error, fix or load warning.
void expect_clean(const Audit& a)
{
    EXPECT_EQ(a.exit_code, 0) << a.result.dump();
    EXPECT_EQ(a.result.value("version", ""), "AC1015");
    EXPECT_TRUE(a.result["audit_errors"].empty()) << a.result["audit_errors"].dump();
    EXPECT_TRUE(a.result["audit_fixes"].empty()) << a.result["audit_fixes"].dump();
    EXPECT_TRUE(a.result["load_warnings"].empty()) << a.result["load_warnings"].dump();
}

std::string hex_of(const Rgb8& c)
{
    char text[8];
    std::snprintf(text, sizeof text, "%02x%02x%02x", c.r, c.g, c.b);
    return text;
}

std::string color_key(const char* type, const Rgb8* c)
{
    return std::string(type) + " " +
           (c ? std::to_string(io::nearest_aci(*c)) + " " + hex_of(*c) : std::string("256 -"));
}

std::map<std::string, int> as_counts(const nlohmann::json& j)
{
    std::map<std::string, int> m;
    for (const auto& [k, v] : j.items())
        m[k] = v.get<int>();
    return m;
}

ScanCloud rainbow(std::size_t n)
{
    ScanCloud c;
    for (std::size_t i = 0; i < n; ++i)
    {
        c.positions.emplace_back(float(i) * 0.5f, std::cos(float(i)), 1.0f / float(i + 1));
        c.colors.push_back(
            {std::uint8_t(i * 53 % 256), std::uint8_t(i * 101 % 256), std::uint8_t(i * 7 % 256)});
    }
    c.line_offsets = {0, std::uint32_t(n)};
    return c;
}

TEST(DxfWriter, NearestAciIsThePaletteEntryClosestToTheColor)
{
    EXPECT_EQ(io::nearest_aci({255, 0, 0}), 1);
    EXPECT_EQ(io::nearest_aci({255, 255, 0}), 2);
    EXPECT_EQ(io::nearest_aci({0, 0, 255}), 5);
    EXPECT_EQ(io::nearest_aci({255, 255, 255}), 7);
    EXPECT_EQ(io::nearest_aci({128, 128, 128}), 8);
    EXPECT_EQ(io::nearest_aci({250, 120, 120}), 11); // 0xFF7F7F
    EXPECT_EQ(io::nearest_aci({1, 1, 1}), 250);      // black is 250 (0 is BYBLOCK)
}

TEST(DxfWriter, ColoredPointsAuditCleanWithTheirAciAndTrueColors)
{
    SKIP_WITHOUT_EZDXF();
    const test::TempDir dir;
    const ScanCloud cloud = rainbow(300);
    const auto path = dir / "points.dxf";
    io::write_scan(cloud, path);
    const Audit a = audit(path);
    expect_clean(a);
    EXPECT_EQ(as_counts(a.result["types"]), (std::map<std::string, int>{{"POINT", 300}}));
    EXPECT_EQ(as_counts(a.result["layers"]), (std::map<std::string, int>{{"POINTS", 300}}));
    std::map<std::string, int> colors;
    for (const Rgb8& c : cloud.colors)
        ++colors[color_key("POINT", &c)];
    EXPECT_EQ(as_counts(a.result["colors"]), colors);
}

TEST(DxfWriter, AMeshIsOne3dFacePerTriangleWithItsMeanColorOrByLayer)
{
    SKIP_WITHOUT_EZDXF();
    const test::TempDir dir;
    ScanCloud cloud = rainbow(5);
    const std::vector<Face> faces{{0, 1, 2}, {1, 3, 2}, {2, 3, 4}};
    const auto path = dir / "mesh.dxf";
    io::write(cloud, faces, path);
    Audit a = audit(path);
    expect_clean(a);
    EXPECT_EQ(as_counts(a.result["types"]), (std::map<std::string, int>{{"3DFACE", 3}}));
    EXPECT_EQ(as_counts(a.result["layers"]), (std::map<std::string, int>{{"MESH", 3}}));
    std::map<std::string, int> colors;
    for (const Face& f : faces)
    {
        int sum[3] = {0, 0, 0};
        for (const auto v : f)
        {
            sum[0] += cloud.colors[v].r;
            sum[1] += cloud.colors[v].g;
            sum[2] += cloud.colors[v].b;
        }
        const Rgb8 mean{std::uint8_t(std::lround(sum[0] / 3.0)),
                        std::uint8_t(std::lround(sum[1] / 3.0)),
                        std::uint8_t(std::lround(sum[2] / 3.0))};
        ++colors[color_key("3DFACE", &mean)];
    }
    EXPECT_EQ(as_counts(a.result["colors"]), colors);

    cloud.colors.clear();
    io::write(cloud, faces, path);
    a = audit(path);
    expect_clean(a);
    EXPECT_EQ(as_counts(a.result["colors"]), (std::map<std::string, int>{{"3DFACE 256 -", 3}}));
}

TEST(DxfWriter, CurvesAreSplinesWithTheirKnotsControlPointsAndWeights)
{
    SKIP_WITHOUT_EZDXF();
    const test::TempDir dir;
    BSplineCurve cubic{.degree = 3,
                       .knots = {0, 0, 0, 0, 0.3, 1, 1, 1, 1},
                       .control = {{0, 0, 0}, {1, 2, 0.5}, {2.5, 2, 1}, {3, 0.1, 0}, {4, 1, 1}},
                       .color = Rgb8{10, 250, 20}};
    const double w = std::sqrt(0.5);
    BSplineCurve circle{.degree = 2,
                        .knots = {0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1},
                        .control = {{2, 0, 1},
                                    {2, 2, 1},
                                    {0, 2, 1},
                                    {-2, 2, 1},
                                    {-2, 0, 1},
                                    {-2, -2, 1},
                                    {0, -2, 1},
                                    {2, -2, 1},
                                    {2, 0, 1}},
                        .weights = {1, w, 1, w, 1, w, 1, w, 1}};
    const std::vector<BSplineCurve> curves{cubic, circle};
    const auto path = dir / "curves.dxf";
    io::write(io::GeometryView(ScanCloud{}, {}, curves), path);
    const Audit a = audit(path);
    expect_clean(a);
    EXPECT_EQ(as_counts(a.result["types"]), (std::map<std::string, int>{{"SPLINE", 2}}));
    EXPECT_EQ(as_counts(a.result["layers"]), (std::map<std::string, int>{{"CURVES", 2}}));
    EXPECT_EQ(
        as_counts(a.result["colors"]),
        (std::map<std::string, int>{{color_key("SPLINE", &*cubic.color), 1}, {"SPLINE 256 -", 1}}));
    const auto& splines = a.result["splines"];
    ASSERT_EQ(splines.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k)
    {
        const BSplineCurve& c = curves[k];
        const auto& s = splines[k];
        EXPECT_EQ(s["degree"].get<int>(), c.degree);
        EXPECT_EQ(s["knots"].get<std::vector<double>>(), c.knots) << k;
        const auto points = s["control_points"].get<std::vector<std::vector<double>>>();
        ASSERT_EQ(points.size(), c.control.size());
        for (std::size_t i = 0; i < points.size(); ++i)
            EXPECT_EQ(Vec3d(points[i][0], points[i][1], points[i][2]), c.control[i]) << k << i;
        EXPECT_EQ(s["weights"].get<std::vector<double>>(), c.weights) << k;
    }
    EXPECT_EQ(splines[0]["flags"].get<int>(), 0) << "not planar, not rational";
    EXPECT_EQ(splines[1]["flags"].get<int>(), 8 | 4) << "planar and rational";
}

TEST(DxfWriter, SurfacesAreTessellatedInto3dFaceQuads)
{
    SKIP_WITHOUT_EZDXF();
    const test::TempDir dir;
    BSplineSurface s;
    s.degree_u = s.degree_v = 3;
    s.count_u = s.count_v = 4;
    s.knots_u = s.knots_v = {0, 0, 0, 0, 1, 1, 1, 1};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            s.control.emplace_back(i, j, std::sin(i + j));
    s.color = Rgb8{0, 0, 255};
    const std::vector<BSplineSurface> surfaces{s};
    ScanCloud cloud = rainbow(4); // and points beside them, on their own layer
    const auto path = dir / "surface.dxf";
    io::write(io::GeometryView(cloud, {}, {}, surfaces), path);
    const Audit a = audit(path);
    expect_clean(a);
    // One span each way: 8 steps (the least), so 8 x 8 quads.
    EXPECT_EQ(as_counts(a.result["types"]),
              (std::map<std::string, int>{{"3DFACE", 64}, {"POINT", 4}}));
    EXPECT_EQ(as_counts(a.result["layers"]),
              (std::map<std::string, int>{{"SURFACES", 64}, {"POINTS", 4}}));
    EXPECT_EQ(as_counts(a.result["colors"])["3DFACE 5 0000ff"], 64);
}

TEST(DxfWriter, InvalidGeometryIsAnErrorAndLeavesNoFile)
{
    const test::TempDir dir;
    BSplineCurve bad{.degree = 2, .knots = {0, 0, 0, 1, 1}, .control = {{0, 0, 0}, {1, 1, 1}}};
    const std::vector<BSplineCurve> curves{bad};
    const auto path = dir / "bad.dxf";
    EXPECT_THROW(io::write(io::GeometryView(ScanCloud{}, {}, curves), path), InvalidInput);
    EXPECT_FALSE(std::filesystem::exists(path));
    ScanCloud cloud = rainbow(3);
    cloud.positions[2].z() = std::nanf("");
    {
        io::AtomicWriter out(path);
        EXPECT_THROW(io::write_dxf(io::GeometryView(cloud), out), InvalidInput);
    }
    EXPECT_FALSE(std::filesystem::exists(path));
}

} // namespace dxf_test
} // namespace colorsurf
