// SPDX-License-Identifier: MIT
#include "colorsurf/io/iges.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/face_builder.h"
#include "colorsurf/io/text.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <string>
#include <string_view>
#include <vector>

namespace colorsurf::io
{

namespace
{

constexpr std::size_t kProgressEvery = 1 << 14;

// ---- fixed-column records ------------------------------------------------------------------

// `v` right-justified in `width` columns (IGES integer fields and sequence numbers).
void put_right(std::string& out, std::string_view text, std::size_t width)
{
    if (text.size() < width)
        out.append(width - text.size(), ' ');
    out.append(text);
}

void put_right(std::string& out, std::uint64_t v, std::size_t width)
{
    char buffer[24];
    put_right(out,
              std::string_view(buffer, static_cast<std::size_t>(format_number(buffer, v) - buffer)),
              width);
}

void put_right(std::string& out, std::int64_t v, std::size_t width)
{
    char buffer[24];
    const char* end = std::to_chars(buffer, buffer + sizeof buffer, v).ptr;
    put_right(out, std::string_view(buffer, static_cast<std::size_t>(end - buffer)), width);
}

// One 80-column record: `data` in columns 1-72 (padded), the section letter in 73 and the
// sequence number right-justified in 74-80.
void put_record(std::string& out, std::string_view data, char letter, std::size_t sequence)
{
    out.append(data);
    out.append(72 - data.size(), ' ');
    out += letter;
    put_right(out, std::uint64_t{sequence}, 7);
    out += '\n';
}

// An IGES real: the shortest text that reads back to the same double, with the decimal point
// IGES requires and an upper-case exponent ("1.E+20", "3.", "-0.125").
std::size_t format_real(char* p, double v)
{
    char* end = std::to_chars(p, p + 32, v).ptr;
    char* e = std::find(p, end, 'e');
    if (std::find(p, e, '.') == e)
    {
        std::memmove(e + 1, e, static_cast<std::size_t>(end - e));
        *e = '.';
        ++end;
        ++e;
    }
    if (e != end)
        *e = 'E';
    return static_cast<std::size_t>(end - p);
}

// Free-format data (the Global and Parameter Data sections): tokens separated by ',' and ended
// by ';', wrapped onto the next record at a delimiter so that no token is split. Parameter Data
// uses columns 1-64 and puts the entity's DE pointer in 66-72; Global uses 1-72.
class FreeFormat
{
public:
    FreeFormat(std::string& out, char letter, std::size_t width)
        : out_(out)
        , letter_(letter)
        , width_(width)
    {
    }

    /// Starts an entity's parameters (P only); returns the number of its first record.
    std::size_t begin(std::size_t de_pointer)
    {
        de_ = de_pointer;
        return sequence_ + 1;
    }
    void integer(std::int64_t v)
    {
        const char* end = std::to_chars(token_, token_ + sizeof token_, v).ptr;
        push(static_cast<std::size_t>(end - token_));
    }
    void real(double v) { push(format_real(token_, v)); }
    void hollerith(std::string_view text)
    {
        char* p = std::to_chars(token_, token_ + 24, text.size()).ptr;
        *p++ = 'H';
        std::memcpy(p, text.data(), text.size());
        push(static_cast<std::size_t>(p - token_) + text.size());
    }
    void empty() { push(0); } // a defaulted field
    /// Ends the entity (or the section) with ';'; returns the records written so far.
    std::size_t end()
    {
        emit(';');
        flush();
        return sequence_;
    }
    std::size_t records() const { return sequence_; }

private:
    void push(std::size_t size)
    {
        if (has_pending_)
            emit(',');
        std::memcpy(pending_, token_, size);
        pending_size_ = size;
        has_pending_ = true;
    }
    void emit(char delimiter)
    {
        if (line_.size() + pending_size_ + 1 > width_)
            flush();
        line_.append(pending_, pending_size_);
        line_ += delimiter;
        has_pending_ = false;
        pending_size_ = 0;
    }
    void flush()
    {
        if (line_.empty())
            return;
        ++sequence_;
        if (width_ == 64)
        {
            line_.append(65 - line_.size(), ' ');
            put_right(line_, std::uint64_t{de_}, 7);
        }
        put_record(out_, line_, letter_, sequence_);
        line_.clear();
    }

    std::string& out_;
    char letter_;
    std::size_t width_;
    std::size_t de_ = 0;
    std::size_t sequence_ = 0;
    std::string line_;
    char token_[96] = {};
    char pending_[96] = {};
    std::size_t pending_size_ = 0;
    bool has_pending_ = false;
};

// ---- geometry checks ------------------------------------------------------------------------

// De Boor's algorithm on homogeneous points (w x, w y, w z, w) at u in the curve's domain.
Vec4d de_boor(int p, const std::vector<double>& knots, const std::vector<Vec4d>& points, double u)
{
    const std::size_t n = points.size(); // control points
    const auto pp = static_cast<std::size_t>(p);
    std::size_t k = pp;
    while (k + 1 < n && knots[k + 1] <= u)
        ++k;
    std::vector<Vec4d> d(pp + 1);
    for (std::size_t j = 0; j <= pp; ++j)
        d[j] = points[j + k - pp];
    for (std::size_t r = 1; r <= pp; ++r)
        for (std::size_t j = pp; j >= r; --j)
        {
            const double lo = knots[j + k - pp];
            const double hi = knots[j + 1 + k - r];
            const double a = hi > lo ? (u - lo) / (hi - lo) : 0.0;
            d[j] = (1.0 - a) * d[j - 1] + a * d[j];
        }
    return d[pp];
}

Vec4d homogeneous(const Vec3d& p, double w)
{
    return {w * p.x(), w * p.y(), w * p.z(), w};
}

Vec3d to_point(const Vec4d& h)
{
    return h.head<3>() / h.w();
}

double size_of(const std::vector<Vec3d>& control)
{
    BBox box;
    for (const Vec3d& p : control)
        box.add(p);
    return std::max(box.diagonal(), 1e-300);
}

// All points within `tolerance` of one plane: its unit normal, else zero.
Vec3d plane_normal(const std::vector<Vec3d>& points, double tolerance)
{
    Vec3d mean = Vec3d::Zero();
    for (const Vec3d& p : points)
        mean += p;
    mean /= static_cast<double>(points.size());
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (const Vec3d& p : points)
        covariance += (p - mean) * (p - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    const Vec3d normal = solver.eigenvectors().col(0).normalized(); // smallest eigenvalue
    for (const Vec3d& p : points)
        if (std::abs((p - mean).dot(normal)) > tolerance)
            return Vec3d::Zero();
    return normal;
}

struct CurveFacts
{
    Vec3d normal = Vec3d::Zero(); // zero = not planar
    bool closed = false;
    bool polynomial = true;
};

bool equal_weights(const std::vector<double>& weights)
{
    return std::all_of(weights.begin(), weights.end(),
                       [&](double w) { return w == weights.front(); });
}

std::vector<Vec4d> homogeneous_points(const std::vector<Vec3d>& control,
                                      const std::vector<double>& weights)
{
    std::vector<Vec4d> h(control.size());
    for (std::size_t i = 0; i < control.size(); ++i)
        h[i] = homogeneous(control[i], weights.empty() ? 1.0 : weights[i]);
    return h;
}

CurveFacts facts_of(const BSplineCurve& c)
{
    CurveFacts f;
    const double tolerance = 1e-12 * size_of(c.control);
    f.normal = plane_normal(c.control, tolerance);
    f.polynomial = equal_weights(c.weights);
    const auto h = homogeneous_points(c.control, c.weights);
    const auto p = static_cast<std::size_t>(c.degree);
    const Vec3d a = to_point(de_boor(c.degree, c.knots, h, c.knots[p]));
    const Vec3d b = to_point(de_boor(c.degree, c.knots, h, c.knots[c.control.size()]));
    f.closed = (a - b).norm() <= tolerance;
    return f;
}

// S(u, v) of a surface: each row's v-curve at v, then the u-curve through them.
Vec3d surface_at(const BSplineSurface& s, const std::vector<Vec4d>& h, double u, double v)
{
    std::vector<Vec4d> column(s.count_u);
    std::vector<Vec4d> row(s.count_v);
    for (std::size_t i = 0; i < s.count_u; ++i)
    {
        std::copy_n(h.begin() + static_cast<std::ptrdiff_t>(i * s.count_v), s.count_v, row.begin());
        column[i] = de_boor(s.degree_v, s.knots_v, row, v);
    }
    return to_point(de_boor(s.degree_u, s.knots_u, column, u));
}

struct SurfaceFacts
{
    bool closed_u = false;
    bool closed_v = false;
    bool polynomial = true;
};

// Closed in u when S(u0, v) = S(u1, v) at samples along v (and likewise in v).
SurfaceFacts facts_of(const BSplineSurface& s)
{
    SurfaceFacts f;
    f.polynomial = equal_weights(s.weights);
    const double tolerance = 1e-12 * size_of(s.control);
    const auto h = homogeneous_points(s.control, s.weights);
    const double u0 = s.knots_u[std::size_t(s.degree_u)], u1 = s.knots_u[s.count_u];
    const double v0 = s.knots_v[std::size_t(s.degree_v)], v1 = s.knots_v[s.count_v];
    constexpr int kSamples = 9;
    f.closed_u = f.closed_v = true;
    for (int k = 0; k < kSamples; ++k)
    {
        const double t = k / double(kSamples - 1);
        const double v = v0 + t * (v1 - v0), u = u0 + t * (u1 - u0);
        if (f.closed_u && (surface_at(s, h, u0, v) - surface_at(s, h, u1, v)).norm() > tolerance)
            f.closed_u = false;
        if (f.closed_v && (surface_at(s, h, u, v0) - surface_at(s, h, u, v1)).norm() > tolerance)
            f.closed_v = false;
    }
    return f;
}

// ---- colors ---------------------------------------------------------------------------------

std::uint32_t key_of(const Rgb8& c)
{
    return (std::uint32_t{c.r} << 16) | (std::uint32_t{c.g} << 8) | c.b;
}

// The distinct colors of the file, quantised when there are more than kIgesMaxColors: each
// channel to the nearest of 2^bits evenly spaced levels from 0 to 255, with the most bits that
// leave at most kIgesMaxColors colors (4 bits always do: 16^3 = 4096).
class ColorTable
{
public:
    explicit ColorTable(std::vector<std::uint32_t> keys)
    {
        distinct_ = unique(keys);
        for (int bits = 7; distinct_.size() > kIgesMaxColors && bits >= 4; --bits)
        {
            levels_ = (1u << bits) - 1;
            std::vector<std::uint32_t> quantised(distinct_.size());
            std::transform(distinct_.begin(), distinct_.end(), quantised.begin(),
                           [this](std::uint32_t k) { return quantise(k); });
            colors_ = unique(std::move(quantised));
            if (colors_.size() <= kIgesMaxColors)
                break;
        }
        if (levels_ == 255)
            colors_ = distinct_;
    }

    std::size_t size() const { return colors_.size(); }
    Rgb8 color(std::size_t i) const
    {
        const std::uint32_t k = colors_[i];
        return {std::uint8_t(k >> 16), std::uint8_t(k >> 8), std::uint8_t(k)};
    }
    /// The index of the definition a color is written as.
    std::size_t index_of(const Rgb8& c) const
    {
        const std::uint32_t k = levels_ == 255 ? key_of(c) : quantise(key_of(c));
        return static_cast<std::size_t>(std::lower_bound(colors_.begin(), colors_.end(), k) -
                                        colors_.begin());
    }

private:
    static std::vector<std::uint32_t> unique(std::vector<std::uint32_t> keys)
    {
        std::sort(keys.begin(), keys.end());
        keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
        return keys;
    }
    std::uint32_t channel(std::uint32_t c) const
    {
        const std::uint32_t level = (c * levels_ + 127) / 255;
        return (level * 255 + levels_ / 2) / levels_;
    }
    std::uint32_t quantise(std::uint32_t k) const
    {
        return (channel((k >> 16) & 255) << 16) | (channel((k >> 8) & 255) << 8) | channel(k & 255);
    }

    std::vector<std::uint32_t> distinct_;
    std::vector<std::uint32_t> colors_;
    std::uint32_t levels_ = 255;
};

// ---- entities -------------------------------------------------------------------------------

struct Entity
{
    std::uint16_t type = 0;
    std::uint16_t form = 0;
    std::uint32_t subscript = 0; // index among its kind, from 1
    std::uint64_t param = 0;     // first P record
    std::uint64_t lines = 0;     // P records
    std::int64_t color = 0;      // 0, or minus the DE pointer of a 314
};

const char* label_of(std::uint16_t type)
{
    switch (type)
    {
    case 116:
        return "POINT";
    case 110:
        return "LINE";
    case 126:
        return "BSCURVE";
    case 128:
        return "BSSURF";
    case 314:
        return "COLOR";
    default:
        return "";
    }
}

void put_directory_entry(std::string& out, const Entity& e, std::size_t sequence)
{
    std::string line;
    line.reserve(72);
    put_right(line, std::uint64_t{e.type}, 8);
    put_right(line, e.param, 8);
    for (int field = 0; field < 6; ++field) // structure, font, level, view, matrix, label
        put_right(line, std::uint64_t{0}, 8);
    line += e.type == 314 ? "00000200" : "00000000"; // 314: a definition (entity use 02)
    put_record(out, line, 'D', sequence);
    line.clear();
    put_right(line, std::uint64_t{e.type}, 8);
    put_right(line, std::uint64_t{0}, 8); // line weight
    put_right(line, e.color, 8);
    put_right(line, e.lines, 8);
    put_right(line, std::uint64_t{e.form}, 8);
    line.append(16, ' '); // reserved
    put_right(line, label_of(e.type), 8);
    put_right(line, std::uint64_t{e.subscript}, 8);
    put_record(out, line, 'D', sequence + 1);
}

// The date IGES wants, YYYYMMDD.HHNNSS in UTC: now, or SOURCE_DATE_EPOCH when set.
std::string iges_date()
{
    std::time_t t = std::time(nullptr);
    if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH"); epoch && *epoch)
    {
        long long seconds = 0;
        const char* end = epoch + std::strlen(epoch);
        if (std::from_chars(epoch, end, seconds).ptr == end && seconds >= 0)
            t = static_cast<std::time_t>(seconds);
    }
    std::tm tm{};
    gmtime_r(&t, &tm);
    char text[32];
    std::snprintf(text, sizeof text, "%04d%02d%02d.%02d%02d%02d", tm.tm_year + 1900, tm.tm_mon + 1,
                  tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec);
    return text;
}

// The target's name, as the writer's temporary file beside it spells it (".NAME.tmpPID_N"),
// printable ASCII only and short enough for one Global record.
std::string file_name_of(const AtomicWriter& out)
{
    std::string name = out.temporary_path().filename().string();
    const auto tmp = name.rfind(".tmp");
    if (name.size() > 1 && name.front() == '.' && tmp != std::string::npos && tmp > 1)
        name = name.substr(1, tmp - 1);
    else
        name = "colorsurf.igs";
    for (char& c : name)
        if (c < 0x20 || c > 0x7e)
            c = '_';
    if (name.size() > 56)
        name.resize(56);
    return name;
}

void check_finite(const Vec3d& p, const char* what, std::size_t i)
{
    if (!p.allFinite())
        throw InvalidInput(std::string("iges: ") + what + " " + std::to_string(i) +
                           " has a non-finite coordinate");
}

} // namespace

Vec3d detail::surface_point(const BSplineSurface& s, double u, double v)
{
    return surface_at(s, homogeneous_points(s.control, s.weights), u, v);
}

void write_iges(const GeometryView& g, AtomicWriter& out, const WriteOptions& options)
{
    const ScanCloud& cloud = g.points;
    const bool mesh = !g.faces.empty();
    // Every check before the first byte.
    for (const BSplineCurve& c : g.curves)
        validate(c);
    for (const BSplineSurface& s : g.surfaces)
        validate(s);
    double max_coordinate = 0.0;
    auto extend = [&](const Vec3d& p)
    { max_coordinate = std::max(max_coordinate, p.cwiseAbs().maxCoeff()); };
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const Vec3d p = cloud.world(i);
        check_finite(p, "point", i);
        extend(p);
    }
    for (std::size_t f = 0; f < g.faces.size(); ++f)
        for (const std::uint32_t v : g.faces[f])
            if (v >= cloud.size())
                throw InvalidInput("iges: face " + std::to_string(f) + " refers to vertex " +
                                   std::to_string(v) + " of " + std::to_string(cloud.size()));
    for (const BSplineCurve& c : g.curves)
        for (const Vec3d& p : c.control)
            extend(p);
    for (const BSplineSurface& s : g.surfaces)
        for (const Vec3d& p : s.control)
            extend(p);

    // Colors first: every entity's D entry points at its 314.
    const bool colored = cloud.has_colors();
    std::vector<std::uint32_t> keys;
    if (colored && !mesh)
        for (const Rgb8& c : cloud.colors)
            keys.push_back(key_of(c));
    if (colored && mesh)
        for (const Face& f : g.faces)
            keys.push_back(key_of(face_color(cloud.colors, f)));
    for (const BSplineCurve& c : g.curves)
        if (c.color)
            keys.push_back(key_of(*c.color));
    for (const BSplineSurface& s : g.surfaces)
        if (s.color)
            keys.push_back(key_of(*s.color));
    const ColorTable colors(std::move(keys));
    auto color_field = [&](const Rgb8& c)
    { return -static_cast<std::int64_t>(2 * colors.index_of(c) + 1); };

    const std::size_t n_points = mesh ? 0 : cloud.size();
    const std::size_t n_entities =
        colors.size() + n_points + g.faces.size() + g.curves.size() + g.surfaces.size();
    std::vector<Entity> entities;
    entities.reserve(n_entities);
    std::string params;
    FreeFormat p(params, 'P', 64);
    auto start = [&](std::uint16_t type, std::uint32_t subscript, std::int64_t color)
    {
        Entity e;
        e.type = type;
        e.subscript = subscript;
        e.color = color;
        e.param = p.begin(2 * entities.size() + 1);
        entities.push_back(e);
        p.integer(type);
    };
    auto finish = [&]
    {
        Entity& e = entities.back();
        e.lines = p.end() + 1 - e.param;
    };
    auto point3 = [&](const Vec3d& v)
    {
        p.real(v.x());
        p.real(v.y());
        p.real(v.z());
    };

    for (std::size_t i = 0; i < colors.size(); ++i)
    {
        start(314, std::uint32_t(i + 1), 0);
        const Rgb8 c = colors.color(i);
        p.real(100.0 * c.r / 255.0);
        p.real(100.0 * c.g / 255.0);
        p.real(100.0 * c.b / 255.0);
        finish();
    }
    const std::size_t total = n_points + g.faces.size();
    for (std::size_t i = 0; i < n_points; ++i)
    {
        start(116, std::uint32_t(i + 1), colored ? color_field(cloud.colors[i]) : 0);
        point3(cloud.world(i));
        p.integer(0); // no display symbol
        finish();
        if (i % kProgressEvery == 0)
            report(options.progress, "write", i, total);
    }
    for (std::size_t f = 0; f < g.faces.size(); ++f)
    {
        // A triangle as a bilinear patch over [0,1]^2: P00 = a, P10 = b, P01 = P11 = c.
        const Face& face = g.faces[f];
        start(128, std::uint32_t(f + 1), colored ? color_field(face_color(cloud.colors, face)) : 0);
        for (const int v : {1, 1, 1, 1, 0, 0, 1, 0, 0}) // K1 K2 M1 M2 PROP1..5
            p.integer(v);
        for (int k = 0; k < 8; ++k) // knots 0 0 1 1, twice
            p.real(k % 4 < 2 ? 0.0 : 1.0);
        for (int k = 0; k < 4; ++k)
            p.real(1.0);
        point3(cloud.world(face[0]));
        point3(cloud.world(face[1]));
        point3(cloud.world(face[2]));
        point3(cloud.world(face[2]));
        for (const double t : {0.0, 1.0, 0.0, 1.0})
            p.real(t);
        finish();
        if (f % kProgressEvery == 0)
            report(options.progress, "write", n_points + f, total);
    }
    std::uint32_t lines = 0;
    std::uint32_t splines = 0;
    for (std::size_t k = 0; k < g.curves.size(); ++k)
    {
        const BSplineCurve& c = g.curves[k];
        // A straight segment (degree 1, two control points, equal weights) is a 110 line.
        if (c.degree == 1 && c.control.size() == 2 &&
            (!c.rational() || c.weights[0] == c.weights[1]))
        {
            start(110, ++lines, c.color ? color_field(*c.color) : 0);
            point3(c.control[0]);
            point3(c.control[1]);
            finish();
            continue;
        }
        const CurveFacts facts = facts_of(c);
        start(126, ++splines, c.color ? color_field(*c.color) : 0);
        const std::size_t n = c.control.size();
        p.integer(static_cast<std::int64_t>(n) - 1);
        p.integer(c.degree);
        p.integer(facts.normal.isZero() ? 0 : 1);
        p.integer(facts.closed ? 1 : 0);
        p.integer(facts.polynomial ? 1 : 0);
        p.integer(0); // not periodic
        for (const double t : c.knots)
            p.real(t);
        for (std::size_t i = 0; i < n; ++i)
            p.real(c.rational() ? c.weights[i] : 1.0);
        for (const Vec3d& v : c.control)
            point3(v);
        p.real(c.knots[std::size_t(c.degree)]);
        p.real(c.knots[n]);
        point3(facts.normal);
        finish();
    }
    for (std::size_t k = 0; k < g.surfaces.size(); ++k)
    {
        const BSplineSurface& s = g.surfaces[k];
        const SurfaceFacts facts = facts_of(s);
        start(128, std::uint32_t(g.faces.size() + k + 1), s.color ? color_field(*s.color) : 0);
        p.integer(static_cast<std::int64_t>(s.count_u) - 1);
        p.integer(static_cast<std::int64_t>(s.count_v) - 1);
        p.integer(s.degree_u);
        p.integer(s.degree_v);
        p.integer(facts.closed_u ? 1 : 0);
        p.integer(facts.closed_v ? 1 : 0);
        p.integer(facts.polynomial ? 1 : 0);
        p.integer(0); // not periodic in u
        p.integer(0); // nor in v
        for (const double t : s.knots_u)
            p.real(t);
        for (const double t : s.knots_v)
            p.real(t);
        // IGES runs the first index (u) fastest; ours is row-major with u the slow index.
        for (std::size_t j = 0; j < s.count_v; ++j)
            for (std::size_t i = 0; i < s.count_u; ++i)
                p.real(s.rational() ? s.weights[i * s.count_v + j] : 1.0);
        for (std::size_t j = 0; j < s.count_v; ++j)
            for (std::size_t i = 0; i < s.count_u; ++i)
                point3(s.at(i, j));
        p.real(s.knots_u[std::size_t(s.degree_u)]);
        p.real(s.knots_u[s.count_u]);
        p.real(s.knots_v[std::size_t(s.degree_v)]);
        p.real(s.knots_v[s.count_v]);
        finish();
    }

    // Start and Global sections.
    std::string head;
    put_record(head, "colorsurf: color scan geometry (points, meshes, B-splines), IGES 5.3", 'S',
               1);
    const std::string date = iges_date();
    FreeFormat global(head, 'G', 72);
    global.hollerith(",");
    global.hollerith(";");
    global.hollerith("colorsurf");             // product id of the sender
    global.hollerith(file_name_of(out));       // file name
    global.hollerith("colorsurf");             // native system
    global.hollerith("colorsurf IGES writer"); // preprocessor version
    global.integer(32);                        // bits of an integer
    global.integer(38);                        // single precision: max power of ten
    global.integer(6);                         // and significant digits
    global.integer(308);                       // double precision: max power of ten
    global.integer(15);                        // and significant digits
    global.hollerith("colorsurf");             // product id for the receiver
    global.real(1.0);                          // model space scale
    global.integer(2);                         // units: millimetres
    global.hollerith("MM");
    global.integer(1); // line weight gradations
    global.real(1.0);  // width of the thickest line
    global.hollerith(date);
    global.real(std::max(1e-6, max_coordinate * 1e-12)); // minimum resolution
    global.real(max_coordinate > 0 ? max_coordinate : 1.0);
    global.empty();         // author
    global.empty();         // organization
    global.integer(11);     // IGES 5.3
    global.integer(0);      // no drafting standard
    global.hollerith(date); // model created or modified
    const std::size_t g_records = global.end();
    out.write(head);

    std::string directory;
    directory.reserve(std::min<std::size_t>(entities.size(), 1 << 16) * 162);
    for (std::size_t k = 0; k < entities.size(); ++k)
    {
        put_directory_entry(directory, entities[k], 2 * k + 1);
        if (directory.size() > (1 << 20))
        {
            out.write(directory);
            directory.clear();
        }
    }
    out.write(directory);
    out.write(params);

    std::string tail;
    tail += 'S';
    put_right(tail, std::uint64_t{1}, 7);
    tail += 'G';
    put_right(tail, std::uint64_t{g_records}, 7);
    tail += 'D';
    put_right(tail, std::uint64_t{2 * entities.size()}, 7);
    tail += 'P';
    put_right(tail, std::uint64_t{p.records()}, 7);
    std::string record;
    put_record(record, tail, 'T', 1);
    out.write(record);
    report(options.progress, "write", total, total);
}

} // namespace colorsurf::io
