// SPDX-License-Identifier: MIT
#include "colorsurf/io/dxf.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/face_builder.h"
#include "colorsurf/io/iges.h"
#include "colorsurf/io/text.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace colorsurf::io
{

namespace
{

constexpr std::size_t kProgressEvery = 1 << 14;

// AutoCAD's default color palette (ACI 0..255), as ezdxf's colors.DXF_DEFAULT_COLORS holds it.
constexpr std::array<std::uint32_t, 256> kAciPalette = {
    0x000000, 0xFF0000, 0xFFFF00, 0x00FF00, 0x00FFFF, 0x0000FF, 0xFF00FF, 0xFFFFFF, 0x808080,
    0xC0C0C0, 0xFF0000, 0xFF7F7F, 0xA50000, 0xA55252, 0x7F0000, 0x7F3F3F, 0x4C0000, 0x4C2626,
    0x260000, 0x261313, 0xFF3F00, 0xFF9F7F, 0xA52900, 0xA56752, 0x7F1F00, 0x7F4F3F, 0x4C1300,
    0x4C2F26, 0x260900, 0x261713, 0xFF7F00, 0xFFBF7F, 0xA55200, 0xA57C52, 0x7F3F00, 0x7F5F3F,
    0x4C2600, 0x4C3926, 0x261300, 0x261C13, 0xFFBF00, 0xFFDF7F, 0xA57C00, 0xA59152, 0x7F5F00,
    0x7F6F3F, 0x4C3900, 0x4C4226, 0x261C00, 0x262113, 0xFFFF00, 0xFFFF7F, 0xA5A500, 0xA5A552,
    0x7F7F00, 0x7F7F3F, 0x4C4C00, 0x4C4C26, 0x262600, 0x262613, 0xBFFF00, 0xDFFF7F, 0x7CA500,
    0x91A552, 0x5F7F00, 0x6F7F3F, 0x394C00, 0x424C26, 0x1C2600, 0x212613, 0x7FFF00, 0xBFFF7F,
    0x52A500, 0x7CA552, 0x3F7F00, 0x5F7F3F, 0x264C00, 0x394C26, 0x132600, 0x1C2613, 0x3FFF00,
    0x9FFF7F, 0x29A500, 0x67A552, 0x1F7F00, 0x4F7F3F, 0x134C00, 0x2F4C26, 0x092600, 0x172613,
    0x00FF00, 0x7FFF7F, 0x00A500, 0x52A552, 0x007F00, 0x3F7F3F, 0x004C00, 0x264C26, 0x002600,
    0x132613, 0x00FF3F, 0x7FFF9F, 0x00A529, 0x52A567, 0x007F1F, 0x3F7F4F, 0x004C13, 0x264C2F,
    0x002609, 0x135817, 0x00FF7F, 0x7FFFBF, 0x00A552, 0x52A57C, 0x007F3F, 0x3F7F5F, 0x004C26,
    0x264C39, 0x002613, 0x13581C, 0x00FFBF, 0x7FFFDF, 0x00A57C, 0x52A591, 0x007F5F, 0x3F7F6F,
    0x004C39, 0x264C42, 0x00261C, 0x135858, 0x00FFFF, 0x7FFFFF, 0x00A5A5, 0x52A5A5, 0x007F7F,
    0x3F7F7F, 0x004C4C, 0x264C4C, 0x002626, 0x135858, 0x00BFFF, 0x7FDFFF, 0x007CA5, 0x5291A5,
    0x005F7F, 0x3F6F7F, 0x00394C, 0x26427E, 0x001C26, 0x135858, 0x007FFF, 0x7FBFFF, 0x0052A5,
    0x527CA5, 0x003F7F, 0x3F5F7F, 0x00264C, 0x26397E, 0x001326, 0x131C58, 0x003FFF, 0x7F9FFF,
    0x0029A5, 0x5267A5, 0x001F7F, 0x3F4F7F, 0x00134C, 0x262F7E, 0x000926, 0x131758, 0x0000FF,
    0x7F7FFF, 0x0000A5, 0x5252A5, 0x00007F, 0x3F3F7F, 0x00004C, 0x26267E, 0x000026, 0x131358,
    0x3F00FF, 0x9F7FFF, 0x2900A5, 0x6752A5, 0x1F007F, 0x4F3F7F, 0x13004C, 0x2F267E, 0x090026,
    0x171358, 0x7F00FF, 0xBF7FFF, 0x5200A5, 0x7C52A5, 0x3F007F, 0x5F3F7F, 0x26004C, 0x39267E,
    0x130026, 0x1C1358, 0xBF00FF, 0xDF7FFF, 0x7C00A5, 0x9152A5, 0x5F007F, 0x6F3F7F, 0x39004C,
    0x42264C, 0x1C0026, 0x581358, 0xFF00FF, 0xFF7FFF, 0xA500A5, 0xA552A5, 0x7F007F, 0x7F3F7F,
    0x4C004C, 0x4C264C, 0x260026, 0x581358, 0xFF00BF, 0xFF7FDF, 0xA5007C, 0xA55291, 0x7F005F,
    0x7F3F6F, 0x4C0039, 0x4C2642, 0x26001C, 0x581358, 0xFF007F, 0xFF7FBF, 0xA50052, 0xA5527C,
    0x7F003F, 0x7F3F5F, 0x4C0026, 0x4C2639, 0x260013, 0x58131C, 0xFF003F, 0xFF7F9F, 0xA50029,
    0xA55267, 0x7F001F, 0x7F3F4F, 0x4C0013, 0x4C262F, 0x260009, 0x581317, 0x000000, 0x656565,
    0x666666, 0x999999, 0xCCCCCC, 0xFFFFFF,
};

// Group code / value pairs, buffered and handed to the writer in large pieces.
class Groups
{
public:
    explicit Groups(AtomicWriter& out)
        : out_(out)
    {
        buffer_.reserve(kFlushAt + 4096);
    }

    void text(int code, std::string_view value)
    {
        put_code(code);
        buffer_.append(value);
        buffer_ += '\n';
        maybe_flush();
    }
    void integer(int code, std::int64_t value)
    {
        put_code(code);
        char digits[24];
        buffer_.append(digits, std::to_chars(digits, digits + sizeof digits, value).ptr);
        buffer_ += '\n';
        maybe_flush();
    }
    void real(int code, double value)
    {
        put_code(code);
        char digits[32];
        buffer_.append(digits, format_number(digits, value));
        buffer_ += '\n';
        maybe_flush();
    }
    /// A point as codes base, base + 10, base + 20 (10/20/30, 11/21/31, ...).
    void point(int base, const Vec3d& p)
    {
        real(base, p.x());
        real(base + 10, p.y());
        real(base + 20, p.z());
    }
    void handle(int code, std::uint64_t h)
    {
        put_code(code);
        char digits[24];
        buffer_.append(digits, std::to_chars(digits, digits + sizeof digits, h, 16).ptr);
        buffer_ += '\n';
    }
    void flush()
    {
        out_.write(buffer_);
        buffer_.clear();
    }

private:
    static constexpr std::size_t kFlushAt = 1 << 20;

    void put_code(int code)
    {
        char digits[8];
        char* end = std::to_chars(digits, digits + sizeof digits, code).ptr;
        buffer_.append(static_cast<std::size_t>(3 - std::min<long>(3, end - digits)), ' ');
        buffer_.append(digits, end);
        buffer_ += '\n';
    }
    void maybe_flush()
    {
        if (buffer_.size() >= kFlushAt)
            flush();
    }

    AtomicWriter& out_;
    std::string buffer_;
};

// Fixed handles of the drawing's structure; entities take theirs from kFirstEntity on.
enum Handle : std::uint64_t
{
    kVportTable = 1,
    kLtypeTable,
    kLtypeByBlock,
    kLtypeByLayer,
    kLtypeContinuous,
    kLayerTable,
    kLayer0,
    kLayerPoints,
    kLayerMesh,
    kLayerCurves,
    kLayerSurfaces,
    kStyleTable,
    kStyleStandard,
    kViewTable,
    kUcsTable,
    kAppidTable,
    kAppidAcad,
    kDimstyleTable,
    kDimstyleStandard,
    kBlockRecordTable,
    kModelSpaceRecord,
    kPaperSpaceRecord,
    kModelSpaceBlock,
    kModelSpaceEnd,
    kPaperSpaceBlock,
    kPaperSpaceEnd,
    kRootDictionary,
    kGroupDictionary,
    kFirstEntity,
};

void begin_table(Groups& g, std::string_view name, Handle handle, int entries)
{
    g.text(0, "TABLE");
    g.text(2, name);
    g.handle(5, handle);
    g.text(330, "0");
    g.text(100, "AcDbSymbolTable");
    g.integer(70, entries);
}

void begin_record(Groups& g, std::string_view type, Handle handle, Handle table,
                  std::string_view subclass, std::string_view name)
{
    g.text(0, type);
    g.handle(type == "DIMSTYLE" ? 105 : 5, handle);
    g.handle(330, table);
    g.text(100, "AcDbSymbolTableRecord");
    g.text(100, subclass);
    g.text(2, name);
    g.integer(70, 0);
}

void write_tables(Groups& g)
{
    g.text(0, "SECTION");
    g.text(2, "TABLES");

    begin_table(g, "VPORT", kVportTable, 0);
    g.text(0, "ENDTAB");

    begin_table(g, "LTYPE", kLtypeTable, 3);
    for (const auto& [handle, name] :
         {std::pair{kLtypeByBlock, "ByBlock"}, std::pair{kLtypeByLayer, "ByLayer"},
          std::pair{kLtypeContinuous, "Continuous"}})
    {
        begin_record(g, "LTYPE", handle, kLtypeTable, "AcDbLinetypeTableRecord", name);
        g.text(3, handle == kLtypeContinuous ? "Solid line" : "");
        g.integer(72, 65);
        g.integer(73, 0);
        g.real(40, 0.0);
    }
    g.text(0, "ENDTAB");

    begin_table(g, "LAYER", kLayerTable, 5);
    for (const auto& [handle, name] :
         {std::pair{kLayer0, "0"}, std::pair{kLayerPoints, "POINTS"}, std::pair{kLayerMesh, "MESH"},
          std::pair{kLayerCurves, "CURVES"}, std::pair{kLayerSurfaces, "SURFACES"}})
    {
        begin_record(g, "LAYER", handle, kLayerTable, "AcDbLayerTableRecord", name);
        g.integer(62, 7);
        g.text(6, "Continuous");
    }
    g.text(0, "ENDTAB");

    begin_table(g, "STYLE", kStyleTable, 1);
    begin_record(g, "STYLE", kStyleStandard, kStyleTable, "AcDbTextStyleTableRecord", "Standard");
    g.real(40, 0.0);
    g.real(41, 1.0);
    g.real(50, 0.0);
    g.integer(71, 0);
    g.real(42, 2.5);
    g.text(3, "txt");
    g.text(4, "");
    g.text(0, "ENDTAB");

    begin_table(g, "VIEW", kViewTable, 0);
    g.text(0, "ENDTAB");
    begin_table(g, "UCS", kUcsTable, 0);
    g.text(0, "ENDTAB");

    begin_table(g, "APPID", kAppidTable, 1);
    begin_record(g, "APPID", kAppidAcad, kAppidTable, "AcDbRegAppTableRecord", "ACAD");
    g.text(0, "ENDTAB");

    begin_table(g, "DIMSTYLE", kDimstyleTable, 1);
    g.text(100, "AcDbDimStyleTable");
    begin_record(g, "DIMSTYLE", kDimstyleStandard, kDimstyleTable, "AcDbDimStyleTableRecord",
                 "Standard");
    g.text(0, "ENDTAB");

    begin_table(g, "BLOCK_RECORD", kBlockRecordTable, 2);
    begin_record(g, "BLOCK_RECORD", kModelSpaceRecord, kBlockRecordTable, "AcDbBlockTableRecord",
                 "*Model_Space");
    begin_record(g, "BLOCK_RECORD", kPaperSpaceRecord, kBlockRecordTable, "AcDbBlockTableRecord",
                 "*Paper_Space");
    g.text(0, "ENDTAB");

    g.text(0, "ENDSEC");
}

void write_block(Groups& g, std::string_view name, Handle record, Handle begin, Handle end,
                 bool paper)
{
    g.text(0, "BLOCK");
    g.handle(5, begin);
    g.handle(330, record);
    g.text(100, "AcDbEntity");
    if (paper)
        g.integer(67, 1);
    g.text(8, "0");
    g.text(100, "AcDbBlockBegin");
    g.text(2, name);
    g.integer(70, 0);
    g.point(10, Vec3d::Zero());
    g.text(3, name);
    g.text(1, "");
    g.text(0, "ENDBLK");
    g.handle(5, end);
    g.handle(330, record);
    g.text(100, "AcDbEntity");
    if (paper)
        g.integer(67, 1);
    g.text(8, "0");
    g.text(100, "AcDbBlockEnd");
}

// Writes the entities of model space, each with a fresh handle.
class Entities
{
public:
    explicit Entities(Groups& g)
        : g_(g)
    {
    }

    void begin(std::string_view type, std::string_view layer, const Rgb8* color)
    {
        g_.text(0, type);
        g_.handle(5, next_++);
        g_.handle(330, kModelSpaceRecord);
        g_.text(100, "AcDbEntity");
        g_.text(8, layer);
        if (color)
        {
            g_.integer(62, nearest_aci(*color));
            g_.integer(420,
                       (std::int64_t{color->r} << 16) | (std::int64_t{color->g} << 8) | color->b);
        }
    }
    void face(std::string_view layer, const Rgb8* color, const Vec3d& a, const Vec3d& b,
              const Vec3d& c, const Vec3d& d)
    {
        begin("3DFACE", layer, color);
        g_.text(100, "AcDbFace");
        g_.point(10, a);
        g_.point(11, b);
        g_.point(12, c);
        g_.point(13, d);
    }
    std::uint64_t next_handle() const { return next_; }

private:
    Groups& g_;
    std::uint64_t next_ = kFirstEntity;
};

// All points within `tolerance` of one plane: its unit normal, else zero.
Vec3d plane_normal(const std::vector<Vec3d>& points)
{
    BBox box;
    Vec3d mean = Vec3d::Zero();
    for (const Vec3d& p : points)
    {
        box.add(p);
        mean += p;
    }
    mean /= static_cast<double>(points.size());
    // The normal of the largest triangle fan from the mean (exact for planar points).
    Vec3d normal = Vec3d::Zero();
    for (std::size_t i = 0; i + 1 < points.size(); ++i)
    {
        const Vec3d n = (points[i] - mean).cross(points[i + 1] - mean);
        normal += normal.dot(n) < 0 ? Vec3d(-n) : n;
    }
    if (normal.norm() == 0.0)
        return Vec3d::Zero();
    normal.normalize();
    const double tolerance = 1e-12 * std::max(box.diagonal(), 1e-300);
    for (const Vec3d& p : points)
        if (std::abs((p - mean).dot(normal)) > tolerance)
            return Vec3d::Zero();
    return normal;
}

// Parameters of a tessellation: 4 steps per knot span, at least 8 and at most 128 in all.
std::vector<double> samples(int degree, std::size_t count, const std::vector<double>& knots)
{
    const double a = knots[std::size_t(degree)], b = knots[count];
    const std::size_t spans = count - std::size_t(degree);
    const std::size_t steps = std::clamp<std::size_t>(4 * spans, 8, 128);
    std::vector<double> t(steps + 1);
    for (std::size_t k = 0; k <= steps; ++k)
        t[k] = a + (b - a) * static_cast<double>(k) / static_cast<double>(steps);
    t.back() = b;
    return t;
}

} // namespace

int nearest_aci(const Rgb8& c)
{
    int best = 1;
    long best_distance = -1;
    for (int i = 1; i < 256; ++i)
    {
        const auto rgb = kAciPalette[static_cast<std::size_t>(i)];
        const long dr = long(rgb >> 16) - c.r, dg = long((rgb >> 8) & 255) - c.g,
                   db = long(rgb & 255) - c.b;
        const long d = dr * dr + dg * dg + db * db;
        if (best_distance < 0 || d < best_distance)
        {
            best = i;
            best_distance = d;
        }
    }
    return best;
}

void write_dxf(const GeometryView& geometry, AtomicWriter& out, const WriteOptions& options)
{
    const ScanCloud& cloud = geometry.points;
    const bool mesh = !geometry.faces.empty();
    for (const BSplineCurve& c : geometry.curves)
        validate(c);
    for (const BSplineSurface& s : geometry.surfaces)
        validate(s);
    BBox box;
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const Vec3d p = cloud.world(i);
        if (!p.allFinite())
            throw InvalidInput("dxf: point " + std::to_string(i) + " has a non-finite coordinate");
        box.add(p);
    }
    for (std::size_t f = 0; f < geometry.faces.size(); ++f)
        for (const std::uint32_t v : geometry.faces[f])
            if (v >= cloud.size())
                throw InvalidInput("dxf: face " + std::to_string(f) + " refers to vertex " +
                                   std::to_string(v) + " of " + std::to_string(cloud.size()));
    // Tessellate first: the header's extents and handle seed come before the entities.
    struct Grid
    {
        std::size_t nu = 0, nv = 0;
        std::vector<Vec3d> points;
    };
    std::vector<Grid> grids;
    for (const BSplineSurface& s : geometry.surfaces)
    {
        Grid grid;
        const auto us = samples(s.degree_u, s.count_u, s.knots_u);
        const auto vs = samples(s.degree_v, s.count_v, s.knots_v);
        grid.nu = us.size();
        grid.nv = vs.size();
        for (const double u : us)
            for (const double v : vs)
            {
                grid.points.push_back(detail::surface_point(s, u, v));
                box.add(grid.points.back());
            }
        grids.push_back(std::move(grid));
    }
    for (const BSplineCurve& c : geometry.curves)
        for (const Vec3d& p : c.control)
            box.add(p);
    std::size_t entity_count =
        (mesh ? geometry.faces.size() : cloud.size()) + geometry.curves.size();
    for (const Grid& grid : grids)
        entity_count += (grid.nu - 1) * (grid.nv - 1);

    Groups g(out);
    g.text(999, "colorsurf DXF writer (AutoCAD R2000)");
    g.text(0, "SECTION");
    g.text(2, "HEADER");
    g.text(9, "$ACADVER");
    g.text(1, "AC1015");
    g.text(9, "$HANDSEED");
    g.handle(5, kFirstEntity + entity_count);
    g.text(9, "$INSUNITS");
    g.integer(70, 4); // millimetres
    g.text(9, "$MEASUREMENT");
    g.integer(70, 1); // metric
    if (!box.empty())
    {
        g.text(9, "$EXTMIN");
        g.point(10, box.min);
        g.text(9, "$EXTMAX");
        g.point(10, box.max);
    }
    g.text(0, "ENDSEC");
    g.text(0, "SECTION");
    g.text(2, "CLASSES");
    g.text(0, "ENDSEC");
    write_tables(g);
    g.text(0, "SECTION");
    g.text(2, "BLOCKS");
    write_block(g, "*Model_Space", kModelSpaceRecord, kModelSpaceBlock, kModelSpaceEnd, false);
    write_block(g, "*Paper_Space", kPaperSpaceRecord, kPaperSpaceBlock, kPaperSpaceEnd, true);
    g.text(0, "ENDSEC");

    g.text(0, "SECTION");
    g.text(2, "ENTITIES");
    Entities e(g);
    const bool colored = cloud.has_colors();
    const std::size_t total = mesh ? geometry.faces.size() : cloud.size();
    if (!mesh)
        for (std::size_t i = 0; i < cloud.size(); ++i)
        {
            e.begin("POINT", "POINTS", colored ? &cloud.colors[i] : nullptr);
            g.text(100, "AcDbPoint");
            g.point(10, cloud.world(i));
            if (i % kProgressEvery == 0)
                report(options.progress, "write", i, total);
        }
    for (std::size_t f = 0; f < geometry.faces.size(); ++f)
    {
        const Face& face = geometry.faces[f];
        const Rgb8 color = colored ? face_color(cloud.colors, face) : Rgb8{};
        const Vec3d c = cloud.world(face[2]);
        e.face("MESH", colored ? &color : nullptr, cloud.world(face[0]), cloud.world(face[1]), c,
               c);
        if (f % kProgressEvery == 0)
            report(options.progress, "write", f, total);
    }
    for (const BSplineCurve& c : geometry.curves)
    {
        e.begin("SPLINE", "CURVES", c.color ? &*c.color : nullptr);
        g.text(100, "AcDbSpline");
        const Vec3d normal = plane_normal(c.control);
        if (!normal.isZero())
            g.point(210, normal);
        const bool rational =
            c.rational() && std::any_of(c.weights.begin(), c.weights.end(),
                                        [&](double w) { return w != c.weights.front(); });
        g.integer(70, (normal.isZero() ? 0 : 8) | (rational ? 4 : 0));
        g.integer(71, c.degree);
        g.integer(72, static_cast<std::int64_t>(c.knots.size()));
        g.integer(73, static_cast<std::int64_t>(c.control.size()));
        g.integer(74, 0);
        g.real(42, 1e-10);
        g.real(43, 1e-10);
        for (const double t : c.knots)
            g.real(40, t);
        for (std::size_t i = 0; i < c.control.size(); ++i)
        {
            g.point(10, c.control[i]);
            if (rational)
                g.real(41, c.weights[i]);
        }
    }
    for (std::size_t k = 0; k < grids.size(); ++k)
    {
        const Grid& grid = grids[k];
        const auto& color = geometry.surfaces[k].color;
        auto at = [&](std::size_t i, std::size_t j) { return grid.points[i * grid.nv + j]; };
        for (std::size_t i = 0; i + 1 < grid.nu; ++i)
            for (std::size_t j = 0; j + 1 < grid.nv; ++j)
                e.face("SURFACES", color ? &*color : nullptr, at(i, j), at(i + 1, j),
                       at(i + 1, j + 1), at(i, j + 1));
    }
    g.text(0, "ENDSEC");

    g.text(0, "SECTION");
    g.text(2, "OBJECTS");
    g.text(0, "DICTIONARY");
    g.handle(5, kRootDictionary);
    g.text(330, "0");
    g.text(100, "AcDbDictionary");
    g.integer(281, 1);
    g.text(3, "ACAD_GROUP");
    g.handle(350, kGroupDictionary);
    g.text(0, "DICTIONARY");
    g.handle(5, kGroupDictionary);
    g.handle(330, kRootDictionary);
    g.text(100, "AcDbDictionary");
    g.integer(281, 1);
    g.text(0, "ENDSEC");
    g.text(0, "EOF");
    g.flush();
    report(options.progress, "write", total, total);
}

} // namespace colorsurf::io
