// SPDX-License-Identifier: MIT
// Our IGES files as OpenCASCADE reads them (issue 14): IGESControl_Reader loads them, with no
// fail message in the load or the transfer, the expected roots and shapes, the colors we
// defined, and geometry that evaluates where fit::evaluate puts ours.
#include "colorsurf/fit/evaluate.h"
#include "colorsurf/io/io.h"
#include "support/test_util.h"

#include <BRep_Tool.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_Curve.hxx>
#include <Geom_RectangularTrimmedSurface.hxx>
#include <Geom_Surface.hxx>
#include <Geom_TrimmedCurve.hxx>
#include <IGESControl_Reader.hxx>
#include <IGESData_ColorEntity.hxx>
#include <IGESData_IGESEntity.hxx>
#include <IGESData_IGESModel.hxx>
#include <IGESGraph_Color.hxx>
#include <Interface_Check.hxx>
#include <Interface_CheckIterator.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Vertex.hxx>
#include <Transfer_TransientProcess.hxx>
#include <XSControl_TransferReader.hxx>
#include <XSControl_WorkSession.hxx>
#include <cmath>
#include <gtest/gtest.h>
#include <map>
#include <string>
#include <vector>

namespace colorsurf
{
namespace
{

// What OCCT made of a file, and every message it had for it.
struct Loaded
{
    IGESControl_Reader reader;
    std::vector<std::string> fails, warnings;
    int roots = 0;
    std::vector<TopoDS_Shape> shapes;
};

void collect(const Interface_CheckIterator& checks, Loaded& out)
{
    for (checks.Start(); checks.More(); checks.Next())
    {
        const Handle(Interface_Check)& check = checks.Value();
        for (int i = 1; i <= check->NbFails(); ++i)
            out.fails.push_back(check->CFail(i));
        for (int i = 1; i <= check->NbWarnings(); ++i)
            out.warnings.push_back(check->CWarning(i));
    }
}

void load(const std::filesystem::path& path, Loaded& out)
{
    ASSERT_EQ(out.reader.ReadFile(path.c_str()), IFSelect_RetDone) << path;
    collect(out.reader.WS()->ModelCheckList(), out);
    out.roots = out.reader.NbRootsForTransfer();
    out.reader.TransferRoots();
    collect(out.reader.WS()->TransferReader()->TransientProcess()->CheckList(Standard_False), out);
    for (int i = 1; i <= out.reader.NbShapes(); ++i)
        out.shapes.push_back(out.reader.Shape(i));
    for (const std::string& f : out.fails)
        ADD_FAILURE() << path.filename() << ": OCCT fail message: " << f;
}

std::size_t count(const std::vector<TopoDS_Shape>& shapes, TopAbs_ShapeEnum kind)
{
    std::size_t n = 0;
    for (const TopoDS_Shape& s : shapes)
        for (TopExp_Explorer e(s, kind); e.More(); e.Next())
            ++n;
    return n;
}

Vec3d to_vec(const gp_Pnt& p)
{
    return {p.X(), p.Y(), p.Z()};
}

// The 8-bit color of an IGES entity's color definition, as OCCT read it.
std::optional<Rgb8> color_of(const Handle(IGESData_IGESEntity) & entity)
{
    const Handle(IGESGraph_Color) color = Handle(IGESGraph_Color)::DownCast(entity->Color());
    if (color.IsNull())
        return std::nullopt;
    double r = 0, g = 0, b = 0;
    color->RGBIntensity(r, g, b);
    return Rgb8{std::uint8_t(std::lround(r * 2.55)), std::uint8_t(std::lround(g * 2.55)),
                std::uint8_t(std::lround(b * 2.55))};
}

BSplineCurve cubic()
{
    BSplineCurve c;
    c.degree = 3;
    c.knots = {0, 0, 0, 0, 0.2, 0.55, 1, 1, 1, 1};
    c.control = {{0, 0, 0}, {10, 20, 5}, {25, 22, -3}, {30, -4, 8}, {45, 1, 2}, {50, 12, 0}};
    c.color = Rgb8{255, 128, 0};
    return c;
}

// The unit circle of radius r as a rational quadratic NURBS (9 points, double knots).
BSplineCurve circle(double r)
{
    const double w = std::sqrt(0.5);
    BSplineCurve c;
    c.degree = 2;
    c.knots = {0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1};
    c.control = {{r, 0, 3},   {r, r, 3},  {0, r, 3},  {-r, r, 3}, {-r, 0, 3},
                 {-r, -r, 3}, {0, -r, 3}, {r, -r, 3}, {r, 0, 3}};
    c.weights = {1, w, 1, w, 1, w, 1, w, 1};
    return c;
}

BSplineSurface bicubic()
{
    BSplineSurface s;
    s.degree_u = s.degree_v = 3;
    s.count_u = 5;
    s.count_v = 6;
    s.knots_u = {0, 0, 0, 0, 0.4, 1, 1, 1, 1};
    s.knots_v = {0, 0, 0, 0, 1, 2, 3, 3, 3, 3};
    for (std::size_t i = 0; i < s.count_u; ++i)
        for (std::size_t j = 0; j < s.count_v; ++j)
            s.control.emplace_back(10.0 * double(i), 7.0 * double(j),
                                   3.0 * std::sin(0.9 * double(i)) * std::cos(0.6 * double(j)));
    s.color = Rgb8{40, 200, 90};
    return s;
}

TEST(OcctIges, ColoredPointsLoadAsVerticesWithTheirColors)
{
    const test::TempDir dir;
    ScanCloud cloud;
    for (int i = 0; i < 60; ++i)
    {
        cloud.positions.emplace_back(0.25f * float(i), std::sin(float(i)), -3.5f + float(i % 4));
        cloud.colors.push_back({std::uint8_t(i % 3 * 100), 17, std::uint8_t(255 - i % 3)});
    }
    cloud.line_offsets = {0, 60};
    const auto path = dir / "points.igs";
    io::write_scan(cloud, path);
    Loaded l;
    load(path, l);
    EXPECT_EQ(l.roots, 60) << "the 314 definitions are no roots";
    EXPECT_TRUE(l.warnings.empty()) << l.warnings.front();
    ASSERT_EQ(l.shapes.size(), 60u);
    for (std::size_t i = 0; i < 60; ++i)
    {
        ASSERT_EQ(l.shapes[i].ShapeType(), TopAbs_VERTEX);
        const Vec3d p = to_vec(BRep_Tool::Pnt(TopoDS::Vertex(l.shapes[i])));
        EXPECT_EQ(p, cloud.positions[i].cast<double>()) << i;
    }
    // The colors, as OCCT's model holds them for each 116.
    const Handle(IGESData_IGESModel) model = Handle(IGESData_IGESModel)::DownCast(l.reader.Model());
    std::size_t point = 0;
    for (int i = 1; i <= model->NbEntities(); ++i)
    {
        const Handle(IGESData_IGESEntity) e = model->Entity(i);
        if (e->TypeNumber() != 116)
            continue;
        const auto c = color_of(e);
        ASSERT_TRUE(c.has_value()) << "point " << point;
        EXPECT_EQ(*c, cloud.colors[point]) << "point " << point;
        ++point;
    }
    EXPECT_EQ(point, 60u);
}

// Samples of a curve's domain against the OCCT edges that cover each (a C0 curve is split into
// several C1 edges, with the same parameters).
void expect_same_curve(const BSplineCurve& ours, const std::vector<TopoDS_Shape>& shapes,
                       std::size_t expected_edges)
{
    std::vector<TopoDS_Edge> edges;
    for (const TopoDS_Shape& s : shapes)
        for (TopExp_Explorer e(s, TopAbs_EDGE); e.More(); e.Next())
            edges.push_back(TopoDS::Edge(e.Current()));
    ASSERT_EQ(edges.size(), expected_edges);
    const auto [a, b] = fit::domain(ours);
    double size = 0;
    for (const Vec3d& p : ours.control)
        size = std::max(size, p.norm());
    for (int k = 0; k <= 50; ++k)
    {
        const double u = a + (b - a) * k / 50.0;
        bool found = false;
        for (const TopoDS_Edge& edge : edges)
        {
            double first = 0, last = 0;
            const Handle(Geom_Curve) curve = BRep_Tool::Curve(edge, first, last);
            ASSERT_FALSE(curve.IsNull());
            Handle(Geom_Curve) basis = curve;
            if (const auto trimmed = Handle(Geom_TrimmedCurve)::DownCast(curve); !trimmed.IsNull())
                basis = trimmed->BasisCurve();
            EXPECT_FALSE(Handle(Geom_BSplineCurve)::DownCast(basis).IsNull())
                << "a B-spline stays a B-spline";
            if (u < first - 1e-12 || u > last + 1e-12)
                continue;
            found = true;
            const Vec3d theirs = to_vec(curve->Value(u));
            EXPECT_LE((theirs - fit::evaluate(ours, u)).norm(), 1e-9 * size) << "u = " << u;
            break;
        }
        EXPECT_TRUE(found) << "no edge covers u = " << u;
    }
}

TEST(OcctIges, ACubicCurveLoadsAsOneEdgeOnTheSameCurve)
{
    const test::TempDir dir;
    const std::vector<BSplineCurve> curves{cubic()};
    const auto path = dir / "cubic.igs";
    io::write(io::GeometryView(ScanCloud{}, {}, curves), path);
    Loaded l;
    load(path, l);
    EXPECT_EQ(l.roots, 1);
    EXPECT_TRUE(l.warnings.empty()) << l.warnings.front();
    expect_same_curve(curves[0], l.shapes, 1);
    const Handle(IGESData_IGESModel) model = Handle(IGESData_IGESModel)::DownCast(l.reader.Model());
    const auto c = color_of(model->Entity(2));
    ASSERT_TRUE(c.has_value());
    EXPECT_EQ(*c, *curves[0].color);
}

TEST(OcctIges, AStraightSegmentLoadsAsOneLineEdgeBetweenItsEnds)
{
    const test::TempDir dir;
    const std::vector<BSplineCurve> curves{
        {.degree = 1, .knots = {0, 0, 1, 1}, .control = {{1, 2, 3}, {4, -2, 3.5}}}};
    const auto path = dir / "segment.igs";
    io::write(io::GeometryView(ScanCloud{}, {}, curves), path);
    EXPECT_NE(test::read_file(path).find("     110"), std::string::npos) << "a 110 line entity";
    Loaded l;
    load(path, l);
    EXPECT_EQ(l.roots, 1);
    EXPECT_TRUE(l.warnings.empty()) << l.warnings.front();
    ASSERT_EQ(count(l.shapes, TopAbs_EDGE), 1u);
    for (const TopoDS_Shape& s : l.shapes)
        for (TopExp_Explorer e(s, TopAbs_EDGE); e.More(); e.Next())
        {
            double first = 0, last = 0;
            const auto curve = BRep_Tool::Curve(TopoDS::Edge(e.Current()), first, last);
            const gp_Pnt a = curve->Value(first), b = curve->Value(last);
            EXPECT_NEAR(a.Distance(gp_Pnt(1, 2, 3)), 0.0, 1e-12);
            EXPECT_NEAR(b.Distance(gp_Pnt(4, -2, 3.5)), 0.0, 1e-12);
            const gp_Pnt mid = curve->Value(0.5 * (first + last));
            EXPECT_NEAR(mid.Distance(gp_Pnt(2.5, 0, 3.25)), 0.0, 1e-12);
        }
}

TEST(OcctIges, ARationalCircleEvaluatesOnTheCircle)
{
    const test::TempDir dir;
    const std::vector<BSplineCurve> curves{circle(7.5)};
    const auto path = dir / "circle.igs";
    io::write(io::GeometryView(ScanCloud{}, {}, curves), path);
    Loaded l;
    load(path, l);
    EXPECT_EQ(l.roots, 1);
    // OCCT splits a C0 B-spline (the double knots) into C1 pieces, and says so in a warning.
    for (const std::string& w : l.warnings)
        EXPECT_NE(w.find("continuity"), std::string::npos) << w;
    std::size_t edges = count(l.shapes, TopAbs_EDGE);
    EXPECT_GE(edges, 1u);
    expect_same_curve(curves[0], l.shapes, edges);
    for (const TopoDS_Shape& s : l.shapes)
        for (TopExp_Explorer e(s, TopAbs_EDGE); e.More(); e.Next())
        {
            double first = 0, last = 0;
            const auto curve = BRep_Tool::Curve(TopoDS::Edge(e.Current()), first, last);
            for (int k = 0; k <= 10; ++k)
            {
                const gp_Pnt p = curve->Value(first + (last - first) * k / 10.0);
                EXPECT_NEAR(std::hypot(p.X(), p.Y()), 7.5, 1e-12 * 7.5);
                EXPECT_NEAR(p.Z(), 3.0, 1e-14);
            }
        }
}

TEST(OcctIges, ABicubicSurfaceLoadsAsOneFaceOnTheSameSurface)
{
    const test::TempDir dir;
    const std::vector<BSplineSurface> surfaces{bicubic()};
    const auto path = dir / "surface.igs";
    io::write(io::GeometryView(ScanCloud{}, {}, {}, surfaces), path);
    Loaded l;
    load(path, l);
    EXPECT_EQ(l.roots, 1);
    EXPECT_TRUE(l.warnings.empty()) << l.warnings.front();
    ASSERT_EQ(count(l.shapes, TopAbs_FACE), 1u);
    TopExp_Explorer e(l.shapes.front(), TopAbs_FACE);
    const Handle(Geom_Surface) surface = BRep_Tool::Surface(TopoDS::Face(e.Current()));
    Handle(Geom_Surface) basis = surface;
    if (const auto t = Handle(Geom_RectangularTrimmedSurface)::DownCast(surface); !t.IsNull())
        basis = t->BasisSurface();
    const auto bspline = Handle(Geom_BSplineSurface)::DownCast(basis);
    ASSERT_FALSE(bspline.IsNull());
    EXPECT_EQ(bspline->UDegree(), 3);
    EXPECT_EQ(bspline->NbUPoles(), 5);
    EXPECT_EQ(bspline->NbVPoles(), 6);
    const BSplineSurface& s = surfaces[0];
    const auto [u0, u1] = fit::domain_u(s);
    const auto [v0, v1] = fit::domain_v(s);
    for (int i = 0; i <= 12; ++i)
        for (int j = 0; j <= 12; ++j)
        {
            const double u = u0 + (u1 - u0) * i / 12.0, v = v0 + (v1 - v0) * j / 12.0;
            const Vec3d theirs = to_vec(surface->Value(u, v));
            EXPECT_LE((theirs - fit::evaluate(s, u, v)).norm(), 1e-9 * 60) << u << ", " << v;
        }
}

TEST(OcctIges, AMeshLoadsAsOneFacePerTriangleThroughItsCorners)
{
    const test::TempDir dir;
    ScanCloud cloud;
    std::vector<Face> faces;
    constexpr std::uint32_t n = 6;
    for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t j = 0; j < n; ++j)
        {
            cloud.positions.emplace_back(float(i), float(j), 0.1f * float(i * j));
            cloud.colors.push_back({std::uint8_t(40 * i), std::uint8_t(40 * j), 128});
        }
    cloud.line_offsets = {0, n * n};
    for (std::uint32_t i = 0; i + 1 < n; ++i)
        for (std::uint32_t j = 0; j + 1 < n; ++j)
        {
            const std::uint32_t a = i * n + j;
            faces.push_back({a, a + n, a + n + 1});
            faces.push_back({a, a + n + 1, a + 1});
        }
    const auto path = dir / "mesh.igs";
    io::write(cloud, faces, path);
    Loaded l;
    load(path, l);
    EXPECT_EQ(l.roots, int(faces.size()));
    EXPECT_TRUE(l.warnings.empty()) << l.warnings.front();
    ASSERT_EQ(l.shapes.size(), faces.size());
    for (std::size_t f = 0; f < faces.size(); ++f)
    {
        ASSERT_EQ(count({l.shapes[f]}, TopAbs_FACE), 1u);
        TopExp_Explorer e(l.shapes[f], TopAbs_FACE);
        const Handle(Geom_Surface) surface = BRep_Tool::Surface(TopoDS::Face(e.Current()));
        const std::array<std::pair<double, double>, 3> at{{{0, 0}, {1, 0}, {0, 1}}};
        for (std::size_t c = 0; c < 3; ++c)
            EXPECT_EQ(to_vec(surface->Value(at[c].first, at[c].second)),
                      cloud.positions[faces[f][c]].cast<double>())
                << "face " << f << " corner " << c;
        EXPECT_EQ(to_vec(surface->Value(1, 1)), cloud.positions[faces[f][2]].cast<double>());
    }
}

} // namespace
} // namespace colorsurf
