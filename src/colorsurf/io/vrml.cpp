// SPDX-License-Identifier: MIT
#include "colorsurf/io/vrml.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/cloud_builder.h"
#include "colorsurf/io/face_builder.h"
#include "colorsurf/io/text.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace colorsurf::io
{

namespace
{

constexpr int kMaxDepth = 200; // nodes nested deeper are refused, so recursion stays bounded
constexpr std::size_t kProgressEvery = 1 << 16;

enum class Tok
{
    End,
    Word, // names, numbers, TRUE / FALSE
    String,
    OpenBrace,
    CloseBrace,
    OpenBracket,
    CloseBracket,
};

struct Token
{
    Tok kind = Tok::End;
    std::string_view text;
    std::size_t line = 1;
};

std::string describe(const Token& t)
{
    return t.kind == Tok::End ? std::string("the end of the file") : excerpt(t.text);
}

// VRML97 lexical rules (ISO/IEC 14772-1 5.1): commas are white space, '#' starts a comment
// outside strings, braces and brackets stand alone.
class Lexer
{
public:
    Lexer(std::string_view data, const std::filesystem::path& source)
        : data_(data)
        , source_(source)
    {
    }

    const Token& peek()
    {
        if (!ready_)
        {
            token_ = scan();
            ready_ = true;
        }
        return token_;
    }
    Token next()
    {
        peek();
        ready_ = false;
        return token_;
    }
    std::size_t offset() const { return pos_; }

private:
    static bool is_delimiter(char c)
    {
        return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ',' || c == '#' ||
               c == '{' || c == '}' || c == '[' || c == ']' || c == '"' || c == '\f' || c == '\v';
    }

    Token scan()
    {
        while (pos_ < data_.size())
        {
            const char c = data_[pos_];
            if (c == '\n')
                ++line_;
            if (c == '#')
            {
                while (pos_ < data_.size() && data_[pos_] != '\n')
                    ++pos_;
                continue;
            }
            if (!(is_space(c) || c == '\n' || c == ','))
                break;
            ++pos_;
        }
        Token t;
        t.line = line_;
        if (pos_ >= data_.size())
            return t;
        const char c = data_[pos_];
        const std::size_t start = pos_;
        switch (c)
        {
        case '{':
            t.kind = Tok::OpenBrace;
            break;
        case '}':
            t.kind = Tok::CloseBrace;
            break;
        case '[':
            t.kind = Tok::OpenBracket;
            break;
        case ']':
            t.kind = Tok::CloseBracket;
            break;
        case '"':
            t.kind = Tok::String;
            for (++pos_; pos_ < data_.size() && data_[pos_] != '"'; ++pos_)
            {
                if (data_[pos_] == '\\')
                    ++pos_;
                if (pos_ < data_.size() && data_[pos_] == '\n')
                    ++line_;
            }
            if (pos_ >= data_.size())
                throw ParseError(source_, t.line, "string not closed before the end of the file");
            ++pos_;
            t.text = data_.substr(start, pos_ - start);
            return t;
        default:
            t.kind = Tok::Word;
            while (pos_ < data_.size() && !is_delimiter(data_[pos_]))
                ++pos_;
            t.text = data_.substr(start, pos_ - start);
            return t;
        }
        ++pos_;
        t.text = data_.substr(start, 1);
        return t;
    }

    std::string_view data_;
    const std::filesystem::path& source_;
    std::size_t pos_ = 0;
    std::size_t line_ = 1;
    Token token_;
    bool ready_ = false;
};

bool is_numeric(std::string_view w)
{
    const char c = w.empty() ? '\0' : w.front();
    return (c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.';
}

bool is_scalar_word(std::string_view w)
{
    return is_numeric(w) || w == "TRUE" || w == "FALSE";
}

bool parse_double(std::string_view s, double& v)
{
    if (!s.empty() && s.front() == '+')
        s.remove_prefix(1);
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && p == s.data() + s.size();
}

bool parse_int(std::string_view s, std::int64_t& v)
{
    if (!s.empty() && s.front() == '+')
        s.remove_prefix(1);
    int base = 10;
    if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X'))
    {
        s.remove_prefix(2);
        base = 16;
    }
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v, base);
    return ec == std::errc() && p == s.data() + s.size();
}

// What a node holds that a geometry needs: the numbers of Coordinate.point, Color.color or
// Normal.vector. An empty type means USE or NULL.
struct NodeData
{
    std::string_view type;
    std::vector<double> values;
    std::size_t line = 0;
    bool has_values = false;
};

// The fields of an IndexedFaceSet or PointSet.
struct Shape
{
    bool faces = false; // IndexedFaceSet (true) or PointSet
    std::size_t line = 0;
    NodeData coord, color, normal;
    std::vector<std::int64_t> coord_index, color_index, normal_index;
    std::size_t coord_index_line = 0, color_index_line = 0;
    bool color_per_vertex = true;
    bool normal_per_vertex = true;
};

class Parser
{
public:
    Parser(std::string_view data, const std::filesystem::path& source, const ReadOptions& options,
           Diagnostics* diagnostics)
        : data_(data)
        , lexer_(data, source)
        , source_(source)
        , options_(options)
        , diagnostics_(diagnostics)
        , frame_(g_.points, options.shift_large_coordinates)
        , faces_(g_.faces, source, options, diagnostics)
    {
    }

    Geometry run()
    {
        if (starts_with_nocase(data_, "#VRML V1.0"))
            throw ParseError(source_, 1, "VRML 1.0 is not supported, only VRML97 (#VRML V2.0)");
        if (data_.substr(0, 10) != "#VRML V2.0")
            throw ParseError(source_, 1,
                             "expected the VRML97 header '#VRML V2.0 utf8', got " +
                                 excerpt(data_.substr(0, data_.find('\n'))));
        while (lexer_.peek().kind != Tok::End)
            statement(0);
        faces_.finish();
        ScanCloud& pts = g_.points;
        pts.end_line();
        channels_.finish(pts);
        if (pts.empty())
            warn(diagnostics_, source_.string() + ": holds no points");
        return std::move(g_);
    }

private:
    [[noreturn]] void fail(std::size_t line, const std::string& message) const
    {
        throw ParseError(source_, line, message);
    }

    Token expect_word(std::string_view what)
    {
        const Token t = lexer_.next();
        if (t.kind != Tok::Word)
            fail(t.line, "expected " + std::string(what) + ", got " + describe(t));
        return t;
    }

    // Skips a bracketed or braced block whose opening token is next, without recursion.
    void skip_block(Tok open, Tok close, std::string_view what)
    {
        const Token first = lexer_.next();
        if (first.kind != open)
            fail(first.line, "expected " + std::string(what) + ", got " + describe(first));
        std::size_t depth = 1;
        while (depth > 0)
        {
            const Token t = lexer_.next();
            if (t.kind == Tok::End)
                fail(first.line, std::string(what) + " opened here is not closed");
            depth += t.kind == open ? 1 : 0;
            depth -= t.kind == close ? 1 : 0;
        }
    }

    // A node statement: [DEF name] Type { ... } | USE name | NULL, and the declarations that may
    // stand where a node does (PROTO, EXTERNPROTO, ROUTE), which are skipped.
    NodeData statement(int depth)
    {
        if (lexer_.offset() / kProgressEvery != progress_step_)
        {
            progress_step_ = lexer_.offset() / kProgressEvery;
            report(options_.progress, "read", lexer_.offset(), data_.size());
        }
        Token t = expect_word("a node");
        if (t.text == "DEF")
        {
            (void)expect_word("a name after DEF");
            t = expect_word("a node after DEF name");
        }
        if (t.text == "USE")
        {
            (void)expect_word("a name after USE");
            return {};
        }
        if (t.text == "NULL")
            return {};
        if (t.text == "ROUTE")
        {
            (void)expect_word("a source after ROUTE");
            (void)expect_word("TO");
            (void)expect_word("a destination after TO");
            return {};
        }
        if (t.text == "PROTO")
        {
            (void)expect_word("a name after PROTO");
            skip_block(Tok::OpenBracket, Tok::CloseBracket, "'[' of the PROTO interface");
            skip_block(Tok::OpenBrace, Tok::CloseBrace, "'{' of the PROTO body");
            return {};
        }
        if (t.text == "EXTERNPROTO")
        {
            (void)expect_word("a name after EXTERNPROTO");
            skip_block(Tok::OpenBracket, Tok::CloseBracket, "'[' of the EXTERNPROTO interface");
            value(depth + 1);
            return {};
        }
        return node(t, depth);
    }

    NodeData node(const Token& type, int depth)
    {
        if (depth > kMaxDepth)
            fail(type.line, "nodes nested deeper than " + std::to_string(kMaxDepth));
        if (is_scalar_word(type.text))
            fail(type.line, "expected a node, got " + excerpt(type.text));
        const Token open = lexer_.next();
        if (open.kind != Tok::OpenBrace)
            fail(open.line, "expected '{' after " + excerpt(type.text) + ", got " + describe(open));
        NodeData out;
        out.type = type.text;
        out.line = type.line;
        const bool face_set = type.text == "IndexedFaceSet";
        const bool point_set = type.text == "PointSet";
        std::string_view data_field;
        if (type.text == "Coordinate")
            data_field = "point";
        else if (type.text == "Color")
            data_field = "color";
        else if (type.text == "Normal")
            data_field = "vector";
        Shape shape;
        shape.faces = face_set;
        shape.line = type.line;
        while (true)
        {
            const Token field = lexer_.next();
            if (field.kind == Tok::CloseBrace)
                break;
            if (field.kind != Tok::Word)
                fail(field.line, "expected a field of " + std::string(type.text) + " (from line " +
                                     std::to_string(type.line) + ") or '}', got " +
                                     describe(field));
            const std::string_view name = field.text;
            if (name == "field" || name == "exposedField")
            {
                (void)expect_word("a field type");
                (void)expect_word("a field name");
                value(depth + 1);
                continue;
            }
            if (name == "eventIn" || name == "eventOut")
            {
                (void)expect_word("an event type");
                (void)expect_word("an event name");
                continue;
            }
            if (!data_field.empty() && name == data_field)
            {
                numbers(out.values, name);
                out.has_values = true;
                continue;
            }
            if (face_set || point_set)
            {
                if (name == "coord")
                {
                    shape.coord = statement(depth + 1);
                    continue;
                }
                if (name == "color")
                {
                    shape.color = statement(depth + 1);
                    continue;
                }
                if (name == "normal" && face_set)
                {
                    shape.normal = statement(depth + 1);
                    continue;
                }
                if (face_set && name == "coordIndex")
                {
                    shape.coord_index_line = field.line;
                    integers(shape.coord_index, name);
                    continue;
                }
                if (face_set && name == "colorIndex")
                {
                    shape.color_index_line = field.line;
                    integers(shape.color_index, name);
                    continue;
                }
                if (face_set && name == "normalIndex")
                {
                    integers(shape.normal_index, name);
                    continue;
                }
                if (face_set && (name == "colorPerVertex" || name == "normalPerVertex"))
                {
                    const Token b = expect_word("TRUE or FALSE");
                    if (b.text != "TRUE" && b.text != "FALSE")
                        fail(b.line, "expected TRUE or FALSE, got " + excerpt(b.text));
                    (name == "colorPerVertex" ? shape.color_per_vertex : shape.normal_per_vertex) =
                        b.text == "TRUE";
                    continue;
                }
            }
            value(depth + 1);
        }
        if (face_set || point_set)
            add(shape);
        return out;
    }

    // Any field value: scalars, strings, a node or a list of either. Nodes inside are parsed, so
    // geometry nested in Transform / Group / Shape children is found.
    void value(int depth)
    {
        const Token& t = lexer_.peek();
        switch (t.kind)
        {
        case Tok::OpenBracket:
        {
            const std::size_t open_line = t.line;
            lexer_.next();
            while (true)
            {
                const Token& e = lexer_.peek();
                if (e.kind == Tok::CloseBracket)
                {
                    lexer_.next();
                    return;
                }
                if (e.kind == Tok::End)
                    fail(open_line, "'[' not closed before the end of the file");
                if (e.kind == Tok::Word && !is_scalar_word(e.text))
                    statement(depth);
                else if (e.kind == Tok::Word || e.kind == Tok::String)
                    lexer_.next();
                else
                    fail(e.line, "expected a value or ']', got " + describe(e));
            }
        }
        case Tok::String:
            lexer_.next();
            return;
        case Tok::Word:
            if (!is_scalar_word(t.text))
            {
                statement(depth);
                return;
            }
            while (lexer_.peek().kind == Tok::Word && is_scalar_word(lexer_.peek().text))
                lexer_.next();
            return;
        default:
            fail(t.line, "expected a field value, got " + describe(t));
        }
    }

    // An MFFloat-like value: [ n n n ... ] or a single group of numbers.
    template <class T, class Parse>
    void list(std::vector<T>& out, std::string_view field, Parse&& parse, const char* kind)
    {
        auto take = [&](const Token& t)
        {
            T v{};
            if (t.kind != Tok::Word || !parse(t.text, v))
                fail(t.line, "expected " + std::string(kind) + " in " + std::string(field) +
                                 ", got " + describe(t));
            out.push_back(v);
        };
        if (lexer_.peek().kind == Tok::OpenBracket)
        {
            const std::size_t open_line = lexer_.next().line;
            while (true)
            {
                const Token t = lexer_.next();
                if (t.kind == Tok::CloseBracket)
                    return;
                if (t.kind == Tok::End)
                    fail(open_line, std::string(field) + ": '[' not closed");
                take(t);
            }
        }
        if (lexer_.peek().kind != Tok::Word || !is_numeric(lexer_.peek().text))
            take(lexer_.next());
        while (lexer_.peek().kind == Tok::Word && is_numeric(lexer_.peek().text))
            take(lexer_.next());
    }
    void numbers(std::vector<double>& out, std::string_view field)
    {
        list(out, field, parse_double, "a number");
    }
    void integers(std::vector<std::int64_t>& out, std::string_view field)
    {
        list(out, field, parse_int, "an integer");
    }

    // Colors of the shape's points from its Color node; false when it has none.
    bool shape_colors(const Shape& s, std::size_t point_count, std::vector<Rgb8>& out)
    {
        if (s.color.type != "Color" || !s.color.has_values)
            return false;
        const auto& c = s.color.values;
        if (c.size() % 3 != 0)
            fail(s.color.line,
                 "Color: expected r g b triples, got " + std::to_string(c.size()) + " numbers");
        for (double v : c)
            if (!(v >= 0 && v <= 1))
            {
                faces_.reject(s.color.line,
                              "Color: expected values in 0..1, got " + excerpt(std::to_string(v)));
                break;
            }
        const std::size_t color_count = c.size() / 3;
        auto color = [&](std::int64_t k)
        {
            auto byte = [](double v) {
                return static_cast<std::uint8_t>(
                    std::lround(std::fmin(std::fmax(v, 0.0), 1.0) * 255));
            };
            const auto i = static_cast<std::size_t>(k);
            return Rgb8{byte(c[3 * i]), byte(c[3 * i + 1]), byte(c[3 * i + 2])};
        };
        out.assign(point_count, Rgb8{255, 255, 255});
        std::vector<bool> set(point_count, false);
        auto assign = [&](std::int64_t point, std::int64_t k, std::size_t position)
        {
            if (k < 0 || k >= static_cast<std::int64_t>(color_count))
                fail(s.color_index_line ? s.color_index_line : s.color.line,
                     "color " + std::to_string(k) + " (entry " + std::to_string(position) +
                         ") is out of range (" + std::to_string(color_count) + " colors)");
            if (point >= 0 && point < static_cast<std::int64_t>(point_count) &&
                !set[static_cast<std::size_t>(point)])
            {
                out[static_cast<std::size_t>(point)] = color(k);
                set[static_cast<std::size_t>(point)] = true;
            }
        };
        const bool per_vertex = !s.faces || s.color_per_vertex;
        if (per_vertex && s.color_index.empty())
        {
            if (color_count < point_count)
                fail(s.color.line, "Color: " + std::to_string(color_count) + " colors for " +
                                       std::to_string(point_count) + " points");
            for (std::size_t i = 0; i < point_count; ++i)
                assign(static_cast<std::int64_t>(i), static_cast<std::int64_t>(i), i);
        }
        else if (per_vertex)
        {
            // colorIndex runs beside coordIndex, -1 for -1.
            const std::size_t n = std::min(s.color_index.size(), s.coord_index.size());
            for (std::size_t k = 0; k < n; ++k)
                if (s.coord_index[k] >= 0)
                    assign(s.coord_index[k], s.color_index[k], k);
        }
        else
        {
            std::size_t face = 0;
            for (std::size_t k = 0; k < s.coord_index.size(); ++k)
            {
                if (s.coord_index[k] < 0)
                {
                    ++face;
                    continue;
                }
                const std::int64_t ci = s.color_index.empty() ? static_cast<std::int64_t>(face)
                                        : face < s.color_index.size() ? s.color_index[face]
                                                                      : -1;
                assign(s.coord_index[k], ci, face);
            }
        }
        return true;
    }

    void add(const Shape& s)
    {
        const std::string kind = s.faces ? "IndexedFaceSet" : "PointSet";
        if (s.coord.type != "Coordinate" || !s.coord.has_values)
        {
            warn(diagnostics_, ParseError(source_, s.line,
                                          kind + " without a Coordinate node (USE is not "
                                                 "followed) skipped")
                                   .what());
            return;
        }
        const auto& p = s.coord.values;
        if (p.size() % 3 != 0)
            fail(s.coord.line, "Coordinate: expected x y z triples, got " +
                                   std::to_string(p.size()) + " numbers");
        const std::size_t n = p.size() / 3;
        std::vector<Rgb8> colors;
        const bool colored = shape_colors(s, n, colors);
        const bool with_normals = s.normal.type == "Normal" && s.normal_per_vertex &&
                                  s.normal_index.empty() && s.normal.values.size() == p.size();
        if (s.normal.type == "Normal" && !with_normals)
            warn(diagnostics_,
                 ParseError(source_, s.normal.line, "Normal not per vertex and unindexed: ignored")
                     .what());
        channels_.begin_mesh(colored, with_normals, g_.points.size());
        const std::int64_t base = faces_.file_vertex_count();
        ScanCloud& pts = g_.points;
        for (std::size_t i = 0; i < n; ++i)
        {
            const double x = p[3 * i], y = p[3 * i + 1], z = p[3 * i + 2];
            if (!frame_.fits(x, y, z))
            {
                faces_.reject(s.coord.line,
                              "Coordinate point " + std::to_string(i) +
                                  ": expected finite coordinates (within the float range)");
                faces_.add_vertex(false);
                continue;
            }
            pts.positions.push_back(frame_(x, y, z));
            faces_.add_vertex(true);
            if (channels_.any_color())
                channels_.add_color(colored ? colors[i] : MeshChannels::kWhite);
            if (with_normals)
            {
                Vec3f v(static_cast<float>(s.normal.values[3 * i]),
                        static_cast<float>(s.normal.values[3 * i + 1]),
                        static_cast<float>(s.normal.values[3 * i + 2]));
                if (!v.allFinite())
                    v.setZero();
                else if (v.norm() > 0)
                    v.normalize();
                channels_.add_normal(v);
            }
        }
        if (!s.faces)
            return;
        std::vector<std::int64_t> corners;
        std::size_t face = 0;
        std::size_t first_bad = 0;
        bool bad = false;
        const auto& ci = s.coord_index;
        for (std::size_t k = 0; k <= ci.size(); ++k)
        {
            if (k < ci.size() && ci[k] >= 0)
            {
                if (ci[k] >= static_cast<std::int64_t>(n) && !bad)
                {
                    bad = true;
                    first_bad = k;
                }
                corners.push_back(base + ci[k]);
                continue;
            }
            if (k < ci.size() && ci[k] != -1)
                fail(s.coord_index_line, "coordIndex[" + std::to_string(k) +
                                             "]: expected a vertex index or -1, got " +
                                             std::to_string(ci[k]));
            if (bad)
                faces_.reject(s.coord_index_line,
                              "coordIndex[" + std::to_string(first_bad) + "]: vertex index " +
                                  std::to_string(ci[first_bad]) + " is out of range (" +
                                  std::to_string(n) + " points)");
            else if (!corners.empty())
                faces_.add_polygon(corners, s.coord_index_line,
                                   kind + " face " + std::to_string(face));
            corners.clear();
            bad = false;
            ++face;
        }
    }

    std::string_view data_;
    Lexer lexer_;
    const std::filesystem::path& source_;
    const ReadOptions& options_;
    Diagnostics* diagnostics_;
    Geometry g_;
    LocalFrame frame_;
    FaceBuilder faces_;
    MeshChannels channels_;
    std::size_t progress_step_ = 0;
};

char* put(char* p, std::string_view s)
{
    std::memcpy(p, s.data(), s.size());
    return p + s.size();
}

} // namespace

Geometry read_vrml(std::string_view data, const std::filesystem::path& source,
                   const ReadOptions& options, Diagnostics* diagnostics)
{
    Parser parser(data, source, options, diagnostics);
    Geometry g = parser.run();
    report(options.progress, "read", data.size(), data.size());
    return g;
}

void write_vrml(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
                const WriteOptions& options)
{
    const UnitColorText& unit = unit_color_text();
    const bool shifted = !points.origin.isZero();
    const bool mesh = !faces.empty();
    // Without a Material a VRML97 viewer draws the geometry unlit (lighting model, ISO/IEC
    // 14772-1 4.14): a mesh as flat silhouettes. A mesh gets a matte diffuse gray, which
    // per-vertex colors replace, so colors show shaded; a PointSet is never lit and takes the
    // emissiveColor when it has no colors (else it would be black).
    std::string head = "#VRML V2.0 utf8\n# written by colorsurf\nShape {\n"
                       "  appearance Appearance {\n    material Material {\n";
    head += mesh ? "      diffuseColor 0.8 0.8 0.8\n      specularColor 0 0 0\n"
                   "      ambientIntensity 0.2\n"
                 : "      emissiveColor 0.8 0.8 0.8\n";
    head += "    }\n  }\n  geometry ";
    head += mesh ? "IndexedFaceSet {\n    solid FALSE\n    colorPerVertex TRUE\n" : "PointSet {\n";
    head += "    coord Coordinate {\n      point [\n";
    out.write(head);
    const std::size_t n = points.size();
    for (std::size_t i = 0; i < n; ++i)
    {
        char* const start = out.reserve(128);
        char* p = put(start, "        ");
        for (int a = 0; a < 3; ++a)
        {
            if (a > 0)
                *p++ = ' ';
            p = shifted ? format_number(p, points.world(i)[a])
                        : format_number(p, points.positions[i][a]);
        }
        p = put(p, ",\n");
        out.commit_bytes(static_cast<std::size_t>(p - start));
        if (i % kProgressEvery == 0)
            report(options.progress, "write", i, n);
    }
    out.write("      ]\n    }\n");
    if (points.has_colors())
    {
        out.write("    color Color {\n      color [\n");
        for (const Rgb8& c : points.colors)
        {
            char* const start = out.reserve(64);
            char* p = put(start, "        ");
            p = unit.put(p, c.r);
            *p++ = ' ';
            p = unit.put(p, c.g);
            *p++ = ' ';
            p = unit.put(p, c.b);
            p = put(p, ",\n");
            out.commit_bytes(static_cast<std::size_t>(p - start));
        }
        out.write("      ]\n    }\n");
    }
    if (mesh && points.has_normals())
    {
        out.write("    normalPerVertex TRUE\n    normal Normal {\n      vector [\n");
        for (const Vec3f& v : points.normals)
        {
            char* const start = out.reserve(128);
            char* p = put(start, "        ");
            for (int a = 0; a < 3; ++a)
            {
                if (a > 0)
                    *p++ = ' ';
                p = format_number(p, v[a]);
            }
            p = put(p, ",\n");
            out.commit_bytes(static_cast<std::size_t>(p - start));
        }
        out.write("      ]\n    }\n");
    }
    if (mesh)
    {
        out.write("    coordIndex [\n");
        for (const Face& f : faces)
        {
            char* const start = out.reserve(96);
            char* p = put(start, "      ");
            for (std::uint32_t v : f)
            {
                p = format_number(p, unsigned{v});
                p = put(p, ", ");
            }
            p = put(p, "-1,\n");
            out.commit_bytes(static_cast<std::size_t>(p - start));
        }
        out.write("    ]\n");
    }
    out.write("  }\n}\n");
    report(options.progress, "write", n, n);
}

} // namespace colorsurf::io
