// SPDX-License-Identifier: MIT
#include "colorsurf/io/ply.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/cloud_builder.h"
#include "colorsurf/io/text.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>
#include <type_traits>
#include <vector>

namespace colorsurf::io
{

namespace
{

// The bytes of an unsigned integer reversed (std::byteswap is C++23).
template <class U>
U byte_swap(U u)
{
    static_assert(std::is_unsigned_v<U>);
#if defined(__GNUC__)
    if constexpr (sizeof(U) == 2)
        return __builtin_bswap16(u);
    else if constexpr (sizeof(U) == 4)
        return __builtin_bswap32(u);
    else if constexpr (sizeof(U) == 8)
        return __builtin_bswap64(u);
#endif
    U out = 0;
    for (std::size_t i = 0; i < sizeof(U); ++i)
        out = static_cast<U>((out << 8) | ((u >> (8 * i)) & 0xff));
    return out;
}

enum class Type : std::uint8_t
{
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Float32,
    Float64,
};

constexpr std::size_t size_of(Type t)
{
    constexpr std::size_t sizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
    return sizes[static_cast<int>(t)];
}

constexpr std::string_view type_name(Type t)
{
    constexpr std::string_view names[] = {"char", "uchar", "short", "ushort",
                                          "int",  "uint",  "float", "double"};
    return names[static_cast<int>(t)];
}

// Whether a number read from ascii text is a value of type t: integer types take only whole
// numbers within their range (a uchar color of 300 or -5, or a face index of 1.5, is a broken
// file, not something to clamp or truncate).
bool fits_type(double v, Type t)
{
    constexpr double lo[] = {-128, 0, -32768, 0, -2147483648.0, 0};
    constexpr double hi[] = {127, 255, 32767, 65535, 2147483647.0, 4294967295.0};
    if (t == Type::Float32 || t == Type::Float64)
        return true; // finiteness is the vertex's business (lenient skips it)
    const auto i = static_cast<int>(t);
    return v >= lo[i] && v <= hi[i] && v == std::floor(v);
}

std::string misfit(double v, Type t)
{
    constexpr std::string_view ranges[] = {
        "-128..127",    "0..255", "-32768..32767", "0..65535", "-2147483648..2147483647",
        "0..4294967295"};
    const bool vowel = type_name(t)[0] == 'i';
    return readable_number(v) + (vowel ? " is not an " : " is not a ") + std::string(type_name(t)) +
           " (a whole number in " + std::string(ranges[static_cast<int>(t)]) + ")";
}

bool parse_type(std::string_view s, Type& t)
{
    static constexpr std::pair<std::string_view, Type> kNames[] = {
        {"char", Type::Int8},      {"int8", Type::Int8},       {"uchar", Type::UInt8},
        {"uint8", Type::UInt8},    {"short", Type::Int16},     {"int16", Type::Int16},
        {"ushort", Type::UInt16},  {"uint16", Type::UInt16},   {"int", Type::Int32},
        {"int32", Type::Int32},    {"uint", Type::UInt32},     {"uint32", Type::UInt32},
        {"float", Type::Float32},  {"float32", Type::Float32}, {"double", Type::Float64},
        {"float64", Type::Float64}};
    for (const auto& [name, type] : kNames)
        if (s == name)
        {
            t = type;
            return true;
        }
    return false;
}

struct Property
{
    std::string name;
    Type type = Type::Float32;
    bool is_list = false;
    Type count_type = Type::UInt8;
};

struct Element
{
    std::string name;
    std::size_t count = 0;
    std::vector<Property> properties;
    std::size_t header_line = 0;

    int find(std::initializer_list<std::string_view> names) const
    {
        for (auto wanted : names)
            for (std::size_t i = 0; i < properties.size(); ++i)
                if (properties[i].name == wanted)
                    return static_cast<int>(i);
        return -1;
    }
    bool fixed_size() const
    {
        for (const auto& p : properties)
            if (p.is_list)
                return false;
        return true;
    }
    std::size_t stride() const
    {
        std::size_t s = 0;
        for (const auto& p : properties)
            s += size_of(p.type);
        return s;
    }
};

enum class Format
{
    Ascii,
    LittleEndian,
    BigEndian,
};

struct Header
{
    Format format = Format::Ascii;
    std::vector<Element> elements;
    ScanMode mode = ScanMode::Unknown;
    std::size_t data_offset = 0;
    std::size_t lines = 0; // header lines, so ascii data line numbers continue from here
    // Stanford range scans: `obj_info num_cols C` / `obj_info num_rows R` give the size of the
    // range_grid element (0 = not given).
    std::size_t grid_cols = 0, grid_rows = 0;
    std::vector<std::string> warnings; // "path:line: ..." for Diagnostics
};

Header parse_header(std::string_view data, const std::filesystem::path& source)
{
    Header h;
    LineCursor cursor(data);
    std::string_view line;
    if (!cursor.next(line) || trim(line) != "ply")
        throw ParseError(source, 1, "expected the PLY magic 'ply', got " + excerpt(line));
    bool have_format = false;
    while (true)
    {
        if (!cursor.next(line))
            throw ParseError(source, cursor.line_no(), "expected 'end_header' before end of file");
        std::vector<std::string_view> w;
        split_words(line, w);
        const std::size_t n = cursor.line_no();
        if (w.empty())
            continue;
        if (w[0] == "end_header")
            break;
        if (w[0] == "comment" || w[0] == "obj_info")
        {
            if (w.size() >= 4 && w[1] == "colorsurf" && w[2] == "scan_mode")
            {
                // A comment: a word we do not know is a warning, as in ASC, never fatal.
                try
                {
                    h.mode = scan_mode_from_string(w[3]);
                }
                catch (const InvalidInput& e)
                {
                    h.warnings.push_back(ParseError(source, n, e.what()).what() +
                                         std::string(" (read as unknown)"));
                }
            }
            if (w[0] == "obj_info" && w.size() >= 2 && (w[1] == "num_cols" || w[1] == "num_rows"))
            {
                std::size_t v = 0;
                if (w.size() != 3 ||
                    std::from_chars(w[2].data(), w[2].data() + w[2].size(), v).ec != std::errc() ||
                    v == 0)
                    throw ParseError(source, n,
                                     "expected 'obj_info " + std::string(w[1]) +
                                         " <count>' with a count of at least 1, got " +
                                         excerpt(line));
                (w[1] == "num_cols" ? h.grid_cols : h.grid_rows) = v;
            }
            continue;
        }
        if (w[0] == "format")
        {
            if (w.size() != 3 || w[2] != "1.0")
                throw ParseError(source, n,
                                 "expected 'format <encoding> 1.0', got " + excerpt(line));
            if (w[1] == "ascii")
                h.format = Format::Ascii;
            else if (w[1] == "binary_little_endian")
                h.format = Format::LittleEndian;
            else if (w[1] == "binary_big_endian")
                h.format = Format::BigEndian;
            else
                throw ParseError(source, n,
                                 "expected ascii, binary_little_endian or binary_big_endian, got " +
                                     excerpt(w[1]));
            have_format = true;
            continue;
        }
        if (w[0] == "element")
        {
            std::size_t count = 0;
            const auto parsed = w.size() == 3
                                    ? std::from_chars(w[2].data(), w[2].data() + w[2].size(), count)
                                    : std::from_chars_result{nullptr, std::errc::invalid_argument};
            if (parsed.ec != std::errc() || parsed.ptr != w[2].data() + w[2].size())
                throw ParseError(source, n,
                                 "expected 'element <name> <count>', got " + excerpt(line));
            h.elements.push_back({std::string(w[1]), count, {}, n});
            continue;
        }
        if (w[0] == "property")
        {
            if (h.elements.empty())
                throw ParseError(source, n, "property before any element");
            Property p;
            if (w.size() == 5 && w[1] == "list")
            {
                p.is_list = true;
                if (!parse_type(w[2], p.count_type) || !parse_type(w[3], p.type))
                    throw ParseError(source, n, "unknown type in " + excerpt(line));
                if (p.count_type == Type::Float32 || p.count_type == Type::Float64)
                    throw ParseError(source, n, "list count type must be an integer type");
                p.name = std::string(w[4]);
            }
            else if (w.size() == 3)
            {
                if (!parse_type(w[1], p.type))
                    throw ParseError(source, n, "unknown type " + excerpt(w[1]));
                p.name = std::string(w[2]);
            }
            else
                throw ParseError(source, n,
                                 "expected 'property <type> <name>' or 'property list <count type> "
                                 "<type> <name>', got " +
                                     excerpt(line));
            h.elements.back().properties.push_back(std::move(p));
            continue;
        }
        throw ParseError(source, n, "unexpected header line " + excerpt(line));
    }
    if (!have_format)
        throw ParseError(source, 2, "expected a 'format' line in the header");
    h.data_offset = cursor.offset();
    h.lines = cursor.line_no();
    return h;
}

template <class T>
T load(const char* p, bool swap)
{
    using U = std::conditional_t<
        sizeof(T) == 1, std::uint8_t,
        std::conditional_t<sizeof(T) == 2, std::uint16_t,
                           std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;
    U u;
    std::memcpy(&u, p, sizeof(U));
    if (swap)
        u = byte_swap(u);
    return std::bit_cast<T>(u);
}

double load_value(Type t, const char* p, bool swap)
{
    switch (t)
    {
    case Type::Int8:
        return load<std::int8_t>(p, swap);
    case Type::UInt8:
        return load<std::uint8_t>(p, swap);
    case Type::Int16:
        return load<std::int16_t>(p, swap);
    case Type::UInt16:
        return load<std::uint16_t>(p, swap);
    case Type::Int32:
        return load<std::int32_t>(p, swap);
    case Type::UInt32:
        return load<std::uint32_t>(p, swap);
    case Type::Float32:
        return load<float>(p, swap);
    case Type::Float64:
        return load<double>(p, swap);
    }
    return 0;
}

// Calls f(T{}) with the C++ type of a PLY type, so loops over a column are typed, not switched.
template <class F>
void with_type(Type t, F&& f)
{
    switch (t)
    {
    case Type::Int8:
        return f(std::int8_t{});
    case Type::UInt8:
        return f(std::uint8_t{});
    case Type::Int16:
        return f(std::int16_t{});
    case Type::UInt16:
        return f(std::uint16_t{});
    case Type::Int32:
        return f(std::int32_t{});
    case Type::UInt32:
        return f(std::uint32_t{});
    case Type::Float32:
        return f(float{});
    case Type::Float64:
        return f(double{});
    }
}

// sink(r, value) for property `offset` of each of n fixed-size records.
template <class Sink>
void for_column(const char* base, std::size_t n, std::size_t stride, std::size_t offset, Type t,
                bool swap, Sink&& sink)
{
    with_type(t,
              [&](auto tag)
              {
                  using T = decltype(tag);
                  const char* q = base + offset;
                  for (std::size_t r = 0; r < n; ++r, q += stride)
                      sink(r, load<T>(q, swap));
              });
}

std::uint8_t color_byte(double v, Type t)
{
    if (t == Type::Float32 || t == Type::Float64)
        v *= 255.0;
    else if (t == Type::UInt16)
        v /= 257.0;
    if (!(v > 0))
        return 0;
    return v >= 255 ? 255 : static_cast<std::uint8_t>(std::lround(v));
}

// The vertex properties colorsurf understands, as indices into Element::properties (-1 = absent).
struct VertexSlots
{
    int x, y, z, r, g, b, nx, ny, nz, intensity, line, sample, line_break;

    explicit VertexSlots(const Element& e)
        : x(e.find({"x"}))
        , y(e.find({"y"}))
        , z(e.find({"z"}))
        , r(e.find({"red", "r", "diffuse_red"}))
        , g(e.find({"green", "g", "diffuse_green"}))
        , b(e.find({"blue", "b", "diffuse_blue"}))
        , nx(e.find({"nx", "normal_x"}))
        , ny(e.find({"ny", "normal_y"}))
        , nz(e.find({"nz", "normal_z"}))
        , intensity(e.find({"intensity", "scalar_intensity", "scalar_Intensity"}))
        , line(e.find({"scan_line"}))
        , sample(e.find({"scan_sample"}))
        , line_break(e.find({"line_break"}))
    {
    }
    bool colors() const { return r >= 0 && g >= 0 && b >= 0; }
    bool normals() const { return nx >= 0 && ny >= 0 && nz >= 0; }
};

// Collects vertices and faces, whatever the encoding.
class Builder
{
public:
    Builder(const Element& vertex, const std::filesystem::path& source, const ReadOptions& options,
            Diagnostics* diagnostics)
        : vertex_(vertex)
        , slots_(vertex)
        , source_(source)
        , options_(options)
        , diagnostics_(diagnostics)
        , frame_(geometry.points, options.shift_large_coordinates)
    {
        for (const char* name : {"x", "y", "z"})
            if (vertex.find({name}) < 0)
                throw ParseError(source, vertex.header_line,
                                 std::string("element vertex has no property ") + name);
        auto& pts = geometry.points;
        pts.positions.reserve(vertex.count);
        if (slots_.colors())
            pts.colors.reserve(vertex.count);
        if (slots_.normals())
            pts.normals.reserve(vertex.count);
        if (slots_.intensity >= 0)
            pts.intensity.reserve(vertex.count);
        if (slots_.sample >= 0)
            pts.sample_index.reserve(vertex.count);
        if (slots_.line_break >= 0)
            pts.line_break.reserve(vertex.count);
    }

    // values[k] is property k of the vertex element; `where` names it for messages.
    void add_vertex(const double* values, std::size_t line_no, std::size_t index)
    {
        auto& pts = geometry.points;
        const double x = values[slots_.x], y = values[slots_.y], z = values[slots_.z];
        if (!frame_.fits(x, y, z))
            return skip_vertex(line_no, "vertex " + std::to_string(index) +
                                            ": expected finite coordinates (within the float "
                                            "range)");
        if (!remap_.empty())
            remap_.push_back(static_cast<std::uint32_t>(pts.size()));
        ++file_vertices_;
        if (slots_.line >= 0)
        {
            const double line = values[slots_.line];
            if (have_line_ && line != current_line_)
                pts.end_line();
            have_line_ = true;
            current_line_ = line;
        }
        pts.positions.push_back(frame_(x, y, z));
        if (slots_.colors())
            pts.colors.push_back({color_byte(values[slots_.r], vertex_.properties[slots_.r].type),
                                  color_byte(values[slots_.g], vertex_.properties[slots_.g].type),
                                  color_byte(values[slots_.b], vertex_.properties[slots_.b].type)});
        if (slots_.normals())
            pts.normals.emplace_back(static_cast<float>(values[slots_.nx]),
                                     static_cast<float>(values[slots_.ny]),
                                     static_cast<float>(values[slots_.nz]));
        if (slots_.intensity >= 0)
            pts.intensity.push_back(static_cast<float>(values[slots_.intensity]));
        if (slots_.sample >= 0)
        {
            const double s = values[slots_.sample];
            pts.sample_index.push_back(s >= 0 && s <= 4294967295.0 ? static_cast<std::uint32_t>(s)
                                                                   : 0u);
        }
        if (slots_.line_break >= 0)
            pts.line_break.push_back(values[slots_.line_break] != 0 ? 1 : 0);
    }

    /// A vertex record that is not read: throws ParseError or, lenient, counts it as skipped.
    /// Faces and grid cells that use it are dropped by finish(), never shifted to a neighbour.
    void skip_vertex(std::size_t line_no, const std::string& message)
    {
        skip_record(line_no, message);
        if (remap_.empty())
        {
            remap_.resize(file_vertices_);
            std::iota(remap_.begin(), remap_.end(), 0u);
        }
        remap_.push_back(kSkipped);
        ++file_vertices_;
    }

    /// A record that is not read: throws ParseError or, lenient, counts it as skipped.
    void skip_record(std::size_t line_no, const std::string& message) const
    {
        if (!options_.lenient)
            throw ParseError(source_, line_no, message);
        if (diagnostics_)
            diagnostics_->skip(ParseError(source_, line_no, message).what());
    }

    /// The data ends early and the read is lenient: what was complete is kept.
    void truncated(const std::string& message) const
    {
        if (diagnostics_)
            diagnostics_->skip(message + " (the complete records before it are kept)");
    }

    /// Maps faces and grid cells from the file's vertex numbers to the stored points, dropping
    /// those that use a skipped vertex or one the file does not hold (lenient reads only).
    void finish()
    {
        const bool identical = remap_.empty() && file_vertices_ == vertex_.count;
        if (identical)
            return;
        auto stored = [&](std::uint32_t v) {
            return v >= file_vertices_ ? kSkipped : remap_.empty() ? v : remap_[v];
        };
        std::size_t dropped = 0;
        std::erase_if(geometry.faces,
                      [&](Face& f)
                      {
                          for (std::uint32_t& v : f)
                              if ((v = stored(v)) == kSkipped)
                              {
                                  ++dropped;
                                  return true;
                              }
                          return false;
                      });
        if (dropped > 0 && diagnostics_)
            diagnostics_->skip(source_.string() + ": " + std::to_string(dropped) +
                               " triangles use vertices that were skipped or are missing; "
                               "dropped");
        for (std::uint32_t& cell : grid)
            if (cell != kNoCell)
                cell = stored(cell) == kSkipped ? kNoCell : stored(cell);
    }

    /// Cell `index` of a range grid of `cols` columns: `count` vertex indices, 0 (no point) or 1.
    void add_grid_cell(const double* indices, std::size_t count, std::size_t line_no,
                       std::size_t index, std::size_t cols)
    {
        if (grid.empty())
            vertex_cell_.assign(vertex_.count, kNoCell);
        std::uint32_t vertex = kNoCell;
        auto bad = [&](const std::string& what)
        {
            const std::string message = "range_grid cell " + std::to_string(index) + " (row " +
                                        std::to_string(index / cols) + ", column " +
                                        std::to_string(index % cols) + "): " + what;
            if (!options_.lenient)
                throw ParseError(source_, line_no, message);
            if (diagnostics_)
                diagnostics_->skip(ParseError(source_, line_no, message).what());
        };
        if (count > 1)
            bad("expected 0 or 1 vertex indices, got " + std::to_string(count));
        else if (count == 1)
        {
            const double v = indices[0];
            if (!(v >= 0 && v < static_cast<double>(vertex_.count)) || v != std::floor(v))
                bad("vertex index " + shown_index(v) + " is out of range (" +
                    std::to_string(vertex_.count) + " vertices)");
            else if (vertex_cell_[static_cast<std::size_t>(v)] != kNoCell)
                bad("vertex " + shown_index(v) + " is already in cell " +
                    std::to_string(vertex_cell_[static_cast<std::size_t>(v)]));
            else
            {
                vertex = static_cast<std::uint32_t>(v);
                vertex_cell_[vertex] = static_cast<std::uint32_t>(index);
            }
        }
        grid.push_back(vertex);
    }

    void add_polygon(const double* indices, std::size_t count, std::size_t line_no,
                     std::size_t index)
    {
        auto bad = [&](const std::string& what)
        {
            const std::string message = "face " + std::to_string(index) + ": " + what;
            if (!options_.lenient)
                throw ParseError(source_, line_no, message);
            if (diagnostics_)
                diagnostics_->skip(ParseError(source_, line_no, message).what());
        };
        if (count < 3)
            return bad("expected at least 3 vertex indices, got " + std::to_string(count));
        for (std::size_t k = 0; k < count; ++k)
        {
            if (!(indices[k] >= 0 && indices[k] < static_cast<double>(vertex_.count)))
                return bad("vertex index " + shown_index(indices[k]) + " is out of range (" +
                           std::to_string(vertex_.count) + " vertices)");
            if (indices[k] != std::floor(indices[k]))
                return bad("vertex index " + shown_index(indices[k]) + " is not a whole number");
        }
        const auto v0 = static_cast<std::uint32_t>(indices[0]);
        for (std::size_t k = 1; k + 1 < count; ++k)
            geometry.faces.push_back({v0, static_cast<std::uint32_t>(indices[k]),
                                      static_cast<std::uint32_t>(indices[k + 1])});
    }

    /// Reads n fixed-size binary vertex records column by column (the fast path). Returns false,
    /// touching nothing, when a coordinate is not finite or float cannot hold it (beyond its
    /// largest, or a nonzero double it would round to 0): the caller then takes the
    /// record-by-record path, which reports it.
    bool add_fixed_records(const char* base, std::size_t n, std::size_t stride,
                           const std::size_t* offsets, bool swap)
    {
        auto& pts = geometry.points;
        if (n == 0 || !pts.empty())
            return n == 0;
        const auto& props = vertex_.properties;
        auto value = [&](int k, std::size_t r)
        { return load_value(props[k].type, base + r * stride + offsets[k], swap); };
        const double x0 = value(slots_.x, 0), y0 = value(slots_.y, 0), z0 = value(slots_.z, 0);
        if (!(std::isfinite(x0) && std::isfinite(y0) && std::isfinite(z0)))
            return false;
        (void)frame_(x0, y0, z0); // fixes the global shift from the first point
        const Vec3d o = pts.origin;
        pts.positions.resize(n);
        const int axes[3] = {slots_.x, slots_.y, slots_.z};
        bool underflow = false; // a nonzero coordinate that became 0
        for (int a = 0; a < 3; ++a)
            for_column(base, n, stride, offsets[axes[a]], props[axes[a]].type, swap,
                       [&](std::size_t r, auto v)
                       {
                           const double d = static_cast<double>(v) - o[a];
                           const float f = static_cast<float>(d);
                           pts.positions[r][a] = f;
                           underflow |= f == 0.0f && d != 0.0;
                       });
        if (underflow)
        {
            pts.positions.clear();
            return false;
        }
        for (const Vec3f& q : pts.positions)
            if (!q.allFinite())
            {
                pts.positions.clear();
                return false;
            }
        file_vertices_ = n;
        if (slots_.colors())
        {
            pts.colors.resize(n);
            const int channels[3] = {slots_.r, slots_.g, slots_.b};
            for (int c = 0; c < 3; ++c)
            {
                const Type t = props[channels[c]].type;
                for_column(base, n, stride, offsets[channels[c]], t, swap,
                           [&](std::size_t r, auto v)
                           {
                               std::uint8_t byte;
                               if constexpr (std::is_same_v<decltype(v), std::uint8_t>)
                                   byte = v;
                               else
                                   byte = color_byte(static_cast<double>(v), t);
                               (&pts.colors[r].r)[c] = byte;
                           });
            }
        }
        if (slots_.normals())
        {
            pts.normals.resize(n);
            const int axes_n[3] = {slots_.nx, slots_.ny, slots_.nz};
            for (int a = 0; a < 3; ++a)
                for_column(base, n, stride, offsets[axes_n[a]], props[axes_n[a]].type, swap,
                           [&](std::size_t r, auto v)
                           { pts.normals[r][a] = static_cast<float>(v); });
        }
        if (slots_.intensity >= 0)
        {
            pts.intensity.resize(n);
            for_column(base, n, stride, offsets[slots_.intensity], props[slots_.intensity].type,
                       swap,
                       [&](std::size_t r, auto v) { pts.intensity[r] = static_cast<float>(v); });
        }
        if (slots_.sample >= 0)
        {
            pts.sample_index.resize(n);
            for_column(base, n, stride, offsets[slots_.sample], props[slots_.sample].type, swap,
                       [&](std::size_t r, auto v)
                       {
                           const double d = static_cast<double>(v);
                           pts.sample_index[r] =
                               d >= 0 && d <= 4294967295.0 ? static_cast<std::uint32_t>(d) : 0u;
                       });
        }
        if (slots_.line_break >= 0)
        {
            pts.line_break.resize(n);
            for_column(
                base, n, stride, offsets[slots_.line_break], props[slots_.line_break].type, swap,
                [&](std::size_t r, auto v) { pts.line_break[r] = v != decltype(v){0} ? 1 : 0; });
        }
        if (slots_.line >= 0)
            for_column(base, n, stride, offsets[slots_.line], props[slots_.line].type, swap,
                       [&](std::size_t r, auto v)
                       {
                           const double line = static_cast<double>(v);
                           if (have_line_ && line != current_line_)
                               pts.line_offsets.push_back(static_cast<std::uint32_t>(r));
                           have_line_ = true;
                           current_line_ = line;
                       });
        return true;
    }

    Geometry geometry;
    std::vector<std::uint32_t> grid; ///< range grid cells, row-major: vertex or kNoCell

    static constexpr std::uint32_t kNoCell = std::numeric_limits<std::uint32_t>::max();
    static constexpr std::uint32_t kSkipped = std::numeric_limits<std::uint32_t>::max();

private:
    // The index as written: an integer when it is one, else the number itself (a huge or
    // fractional value must not overflow the conversion).
    static std::string shown_index(double v)
    {
        return std::abs(v) < 9e15 && v == std::floor(v) ? std::to_string(static_cast<long long>(v))
                                                        : excerpt(std::to_string(v));
    }

    const Element& vertex_;
    VertexSlots slots_;
    const std::filesystem::path& source_;
    const ReadOptions& options_;
    Diagnostics* diagnostics_;
    std::vector<std::uint32_t> vertex_cell_; ///< the grid cell holding each vertex, or kNoCell
    std::vector<std::uint32_t> remap_;       ///< file vertex -> stored point; empty while identical
    std::size_t file_vertices_ = 0;          ///< vertex records read or skipped so far
    LocalFrame frame_;
    bool have_line_ = false;
    double current_line_ = 0;
};

int face_list(const Element& e)
{
    const int k = e.find({"vertex_indices", "vertex_index"});
    return k >= 0 && e.properties[k].is_list ? k : -1;
}

void read_ascii(std::string_view body, const Header& h, Builder& builder,
                const std::filesystem::path& source, const ReadOptions& options)
{
    LineCursor cursor(body);
    std::vector<double> values(4096);
    std::string_view line;
    for (const Element& e : h.elements)
    {
        const bool is_vertex = e.name == "vertex";
        const bool is_grid = e.name == "range_grid";
        const int face_prop = e.name == "face" || is_grid ? face_list(e) : -1;
        for (std::size_t r = 0; r < e.count; ++r)
        {
            bool ended = false;
            do
            {
                ended = !cursor.next(line);
            } while (!ended && trim(line).empty());
            if (ended)
            {
                const std::string message = "expected " + std::to_string(e.count) + " " + e.name +
                                            " records, the file ends after " + std::to_string(r);
                if (!options.lenient)
                    throw ParseError(source, h.lines + cursor.line_no(), message);
                builder.truncated(ParseError(source, h.lines + cursor.line_no(), message).what());
                return;
            }
            const std::size_t line_no = h.lines + cursor.line_no();
            if (r % 65536 == 0)
                report(options.progress, "read", cursor.offset(), body.size());
            // A broken record: fatal, or with --lenient skipped (a vertex through the builder,
            // so faces that use it are dropped rather than shifted).
            auto reject = [&](const std::string& what)
            {
                const std::string message = e.name + " " + std::to_string(r) + ": " + what;
                if (is_vertex)
                    builder.skip_vertex(line_no, message);
                else
                    builder.skip_record(line_no, message);
            };
            const NumberSplit split =
                split_numbers(line, values.data(), static_cast<int>(values.size()));
            if (split.count < 0)
            {
                reject("expected a number, got " + excerpt(split.bad_token));
                continue;
            }
            if (split.count > static_cast<int>(values.size()))
            {
                reject("more than " + std::to_string(values.size()) + " numbers");
                continue;
            }
            // Walk the properties over the numbers; lists carry their own count.
            std::size_t at = 0;
            const auto n = static_cast<std::size_t>(split.count);
            std::array<double, 64> props{};
            const double* face_indices = nullptr;
            std::size_t face_count = 0;
            std::string problem;
            for (std::size_t k = 0; k < e.properties.size() && problem.empty(); ++k)
            {
                const Property& p = e.properties[k];
                if (at >= n)
                {
                    problem = "expected property " + p.name + ", the line ends";
                    break;
                }
                if (!p.is_list)
                {
                    if (!fits_type(values[at], p.type))
                        problem = "property " + p.name + ": " + misfit(values[at], p.type);
                    else if (k < props.size())
                        props[k] = values[at];
                    ++at;
                    continue;
                }
                const double c = values[at++];
                if (!fits_type(c, p.count_type))
                    problem = "the length of list " + p.name + ": " + misfit(c, p.count_type);
                else if (!(c >= 0 && c <= static_cast<double>(n - at)))
                    problem = "list " + p.name + " claims " + readable_number(c) +
                              " entries, the line has " + std::to_string(n - at);
                else
                {
                    const auto count = static_cast<std::size_t>(c);
                    for (std::size_t j = 0; j < count && problem.empty(); ++j)
                        if (!fits_type(values[at + j], p.type))
                            problem = "list " + p.name + " entry " + std::to_string(j) + ": " +
                                      misfit(values[at + j], p.type);
                    if (static_cast<int>(k) == face_prop)
                    {
                        face_indices = values.data() + at;
                        face_count = count;
                    }
                    at += count;
                }
            }
            if (problem.empty() && at != n)
                problem = "expected " + std::to_string(at) + " numbers, got " + std::to_string(n);
            if (!problem.empty())
            {
                reject(problem);
                continue;
            }
            if (is_vertex)
                builder.add_vertex(props.data(), line_no, r);
            else if (is_grid)
                builder.add_grid_cell(face_indices, face_count, line_no, r, h.grid_cols);
            else if (face_indices)
                builder.add_polygon(face_indices, face_count, line_no, r);
        }
    }
    // Records beyond the header's counts are data the header does not describe: a count left
    // too small by an edit would otherwise drop them without a word.
    while (cursor.next(line))
    {
        if (trim(line).empty())
            continue;
        const std::string message = "data after the last of the records the header declares (" +
                                    [&]
        {
            std::string counts;
            for (const Element& e : h.elements)
                counts += (counts.empty() ? "" : ", ") + std::to_string(e.count) + " " + e.name;
            return counts;
        }() + "): is a count in the header too small?";
        if (!options.lenient)
            throw ParseError(source, h.lines + cursor.line_no(), message);
        builder.skip_record(h.lines + cursor.line_no(), message + " (ignored)");
        return;
    }
}

void read_binary(std::string_view body, const Header& h, Builder& builder,
                 const std::filesystem::path& source, const ReadOptions& options)
{
    const bool swap = (h.format == Format::BigEndian) != (std::endian::native == std::endian::big);
    const char* p = body.data();
    const char* const end = body.data() + body.size();
    // The data ends inside a record: fatal, or with --lenient the records before it are kept.
    struct Truncated : ParseError
    {
        using ParseError::ParseError;
    };
    auto truncated = [&](const Element& e, std::size_t r)
    {
        return Truncated(source, 0,
                         "binary data ends inside " + e.name + " " + std::to_string(r) + " of " +
                             std::to_string(e.count));
    };
    std::vector<double> list_values;
    std::array<double, 64> props{};
    try
    {
        for (const Element& e : h.elements)
        {
            const bool is_vertex = e.name == "vertex";
            const bool is_grid = e.name == "range_grid";
            const int face_prop = e.name == "face" || is_grid ? face_list(e) : -1;
            if (e.fixed_size())
            {
                // Fixed-size records: check the whole extent once, then read without bounds checks.
                const std::size_t stride = e.stride();
                std::size_t count = e.count;
                if (stride > 0 && e.count > static_cast<std::size_t>(end - p) / stride)
                {
                    if (!options.lenient || !is_vertex)
                        throw truncated(e, static_cast<std::size_t>(end - p) / stride);
                    count = static_cast<std::size_t>(end - p) / stride; // read those, then stop
                }
                if (!is_vertex)
                {
                    p += stride * e.count;
                    continue;
                }
                std::array<std::size_t, 64> offsets{};
                std::size_t off = 0;
                const std::size_t np = std::min(e.properties.size(), props.size());
                for (std::size_t k = 0; k < np; ++k)
                {
                    offsets[k] = off;
                    off += size_of(e.properties[k].type);
                }
                if (builder.add_fixed_records(p, count, stride, offsets.data(), swap))
                    p += stride * count;
                else
                    for (std::size_t r = 0; r < count; ++r, p += stride)
                    {
                        for (std::size_t k = 0; k < np; ++k)
                            props[k] = load_value(e.properties[k].type, p + offsets[k], swap);
                        builder.add_vertex(props.data(), 0, r);
                        if (r % 65536 == 0)
                            report(options.progress, "read",
                                   static_cast<std::size_t>(p - body.data()), body.size());
                    }
                if (count < e.count)
                    throw truncated(e, count);
                continue;
            }
            for (std::size_t r = 0; r < e.count; ++r)
            {
                std::size_t face_count = 0;
                for (std::size_t k = 0; k < e.properties.size(); ++k)
                {
                    const Property& prop = e.properties[k];
                    if (!prop.is_list)
                    {
                        const std::size_t s = size_of(prop.type);
                        if (static_cast<std::size_t>(end - p) < s)
                            throw truncated(e, r);
                        if (k < props.size())
                            props[k] = load_value(prop.type, p, swap);
                        p += s;
                        continue;
                    }
                    const std::size_t cs = size_of(prop.count_type);
                    if (static_cast<std::size_t>(end - p) < cs)
                        throw truncated(e, r);
                    const double c = load_value(prop.count_type, p, swap);
                    p += cs;
                    const std::size_t s = size_of(prop.type);
                    if (!(c >= 0))
                        throw ParseError(source, 0,
                                         e.name + " " + std::to_string(r) + ": the list '" +
                                             prop.name + "' has a negative length (" +
                                             readable_number(c) + ")");
                    if (static_cast<std::size_t>(c) > static_cast<std::size_t>(end - p) / s)
                        throw truncated(e, r);
                    const auto count = static_cast<std::size_t>(c);
                    if (static_cast<int>(k) == face_prop)
                    {
                        list_values.resize(count);
                        for (std::size_t j = 0; j < count; ++j)
                            list_values[j] = load_value(prop.type, p + j * s, swap);
                        face_count = count;
                    }
                    p += count * s;
                }
                if (is_vertex)
                    builder.add_vertex(props.data(), 0, r);
                else if (is_grid)
                    builder.add_grid_cell(list_values.data(), face_count, 0, r, h.grid_cols);
                else if (face_prop >= 0)
                    builder.add_polygon(list_values.data(), face_count, 0, r);
                if (r % 65536 == 0)
                    report(options.progress, "read", static_cast<std::size_t>(p - body.data()),
                           body.size());
            }
        }
    }
    catch (const Truncated& error)
    {
        if (!options.lenient)
            throw;
        builder.truncated(error.what());
    }
}

/// Turns the vertices of a range scan into an organized cloud: one scan line per grid row that
/// holds a point, the points in column order with their column as sample index. Vertices in no
/// cell are dropped, faces renumbered (those using a dropped vertex dropped too).
void organize_by_grid(Geometry& g, const std::vector<std::uint32_t>& grid, std::size_t cols,
                      const std::filesystem::path& source, Diagnostics* diagnostics)
{
    const ScanCloud& in = g.points;
    ScanCloud out;
    out.origin = in.origin;
    out.mode = in.mode;
    std::vector<std::uint32_t> renumbered(in.size(), Builder::kNoCell);
    std::size_t kept = 0;
    for (std::uint32_t v : grid)
        kept += v != Builder::kNoCell && v < in.size();
    out.positions.reserve(kept);
    out.sample_index.reserve(kept);
    for (std::size_t cell = 0; cell < grid.size(); ++cell)
    {
        const std::uint32_t v = grid[cell];
        if (v != Builder::kNoCell && v < in.size())
        {
            renumbered[v] = static_cast<std::uint32_t>(out.size());
            out.positions.push_back(in.positions[v]);
            if (in.has_colors())
                out.colors.push_back(in.colors[v]);
            if (in.has_normals())
                out.normals.push_back(in.normals[v]);
            if (in.has_intensity())
                out.intensity.push_back(in.intensity[v]);
            if (in.has_line_breaks())
                out.line_break.push_back(in.line_break[v]);
            out.sample_index.push_back(static_cast<std::uint32_t>(cell % cols));
        }
        if ((cell + 1) % cols == 0)
            out.end_line();
    }
    out.end_line();
    std::size_t dropped_faces = 0;
    std::vector<Face> faces;
    faces.reserve(g.faces.size());
    auto renumber = [&](std::uint32_t v)
    { return v < renumbered.size() ? renumbered[v] : Builder::kNoCell; };
    for (const Face& f : g.faces)
    {
        const Face r{renumber(f[0]), renumber(f[1]), renumber(f[2])};
        if (r[0] == Builder::kNoCell || r[1] == Builder::kNoCell || r[2] == Builder::kNoCell)
            ++dropped_faces;
        else
            faces.push_back(r);
    }
    if (kept < in.size())
        warn(diagnostics, source.string() + ": " + std::to_string(in.size() - kept) +
                              " vertices in no range_grid cell dropped" +
                              (dropped_faces ? ", with the " + std::to_string(dropped_faces) +
                                                   " faces using them"
                                             : std::string()));
    g.points = std::move(out);
    g.faces = std::move(faces);
}

} // namespace

Geometry read_ply(std::string_view data, const std::filesystem::path& source,
                  const ReadOptions& options, Diagnostics* diagnostics)
{
    const Header h = parse_header(data, source);
    for (const std::string& w : h.warnings)
        warn(diagnostics, w);
    const Element* vertex = nullptr;
    bool has_faces = false;
    const Element* face = nullptr;
    const Element* grid = nullptr;
    for (const Element& e : h.elements)
    {
        // One layout per element name: a second "vertex" or "face" would be read with the
        // first one's (found by fuzz_ply).
        if (e.name == "vertex" || e.name == "face" || e.name == "range_grid")
        {
            const Element*& seen = e.name == "vertex" ? vertex : e.name == "face" ? face : grid;
            if (seen)
                throw ParseError(source, e.header_line,
                                 "element " + e.name + " is declared twice (first on line " +
                                     std::to_string(seen->header_line) + ")");
            seen = &e;
        }
        if (e.name == "face" && e.count > 0)
        {
            if (face_list(e) < 0)
                throw ParseError(source, e.header_line,
                                 "element face has no list property vertex_indices");
            has_faces = true;
        }
        if (e.properties.size() > 64 && e.name == "vertex")
            throw ParseError(source, e.header_line, "more than 64 vertex properties");
    }
    if (grid)
    {
        // Stanford range scans (also read by MeshLab): cell (row, column) of the scanner's grid
        // lists the vertex sampled there, or none.
        if (face_list(*grid) < 0)
            throw ParseError(source, grid->header_line,
                             "element range_grid has no list property vertex_indices");
        if (h.grid_cols == 0 || h.grid_rows == 0)
            throw ParseError(source, grid->header_line,
                             "element range_grid needs 'obj_info num_cols <C>' and "
                             "'obj_info num_rows <R>' in the header");
        if (h.grid_rows > std::numeric_limits<std::size_t>::max() / h.grid_cols ||
            grid->count != h.grid_rows * h.grid_cols)
            throw ParseError(source, grid->header_line,
                             "element range_grid has " + std::to_string(grid->count) +
                                 " cells, expected num_rows x num_cols = " +
                                 std::to_string(h.grid_rows) + " x " + std::to_string(h.grid_cols));
    }
    if (!vertex)
    {
        if (has_faces || (grid && grid->count > 0))
            throw ParseError(source, 0,
                             std::string(has_faces ? "faces" : "a range grid") +
                                 " without an element vertex");
        Geometry empty;
        warn(diagnostics, source.string() + ": holds no points");
        return empty;
    }
    // Each vertex takes at least one byte (binary) or two characters (ascii): a count beyond that
    // is a corrupt header, caught before reserving memory for it.
    const std::string_view body = data.substr(h.data_offset);
    for (const Element& e : h.elements)
        if (e.count > body.size())
            throw ParseError(source, e.header_line,
                             "element " + e.name + " claims " + std::to_string(e.count) +
                                 " records, more than the file's " + std::to_string(body.size()) +
                                 " data bytes can hold");
    Builder builder(*vertex, source, options, diagnostics);
    if (h.format == Format::Ascii)
        read_ascii(body, h, builder, source, options);
    else
        read_binary(body, h, builder, source, options);
    builder.finish();
    Geometry g = std::move(builder.geometry);
    g.points.end_line();
    g.points.mode = h.mode;
    if (grid)
        organize_by_grid(g, builder.grid, h.grid_cols, source, diagnostics);
    if (g.points.empty())
        warn(diagnostics, source.string() + ": holds no points");
    report(options.progress, "read", body.size(), body.size());
    return g;
}

namespace
{

template <class T>
char* store(char* p, T v, bool swap)
{
    if (swap)
    {
        using U =
            std::conditional_t<sizeof(T) == 2, std::uint16_t,
                               std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
        if constexpr (sizeof(T) > 1)
        {
            const U u = byte_swap(std::bit_cast<U>(v));
            std::memcpy(p, &u, sizeof(U));
            return p + sizeof(T);
        }
    }
    std::memcpy(p, &v, sizeof(T));
    return p + sizeof(T);
}

} // namespace

void write_ply(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
               const WriteOptions& options)
{
    const bool ascii = options.encoding == Encoding::Ascii;
    const bool big = options.encoding == Encoding::BinaryBigEndian;
    const bool swap = big != (std::endian::native == std::endian::big);
    const bool shifted = !points.origin.isZero();
    const bool lines = points.line_count() > 1;
    const char* coord = shifted ? "double" : "float";

    std::string header = "ply\nformat ";
    header += ascii ? "ascii" : big ? "binary_big_endian" : "binary_little_endian";
    header += " 1.0\ncomment written by colorsurf\n";
    if (points.mode != ScanMode::Unknown)
        header += "comment colorsurf scan_mode " + std::string(to_string(points.mode)) + "\n";
    header += "element vertex " + std::to_string(points.size()) + "\n";
    for (const char* axis : {"x", "y", "z"})
        header += std::string("property ") + coord + " " + axis + "\n";
    if (points.has_colors())
        header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    if (points.has_normals())
        header += "property float nx\nproperty float ny\nproperty float nz\n";
    if (points.has_intensity())
        header += "property float intensity\n";
    if (lines)
        header += "property uint scan_line\n";
    if (points.has_sample_index())
        header += "property uint scan_sample\n";
    if (points.has_line_breaks())
        header += "property uchar line_break\n";
    if (!faces.empty())
        header += "element face " + std::to_string(faces.size()) +
                  "\nproperty list uchar uint vertex_indices\n";
    header += "end_header\n";
    out.write(header);

    for (std::size_t k = 0; k < points.line_count(); ++k)
    {
        const auto [begin, end] = points.line_range(k);
        const auto line = static_cast<std::uint32_t>(k);
        for (std::size_t i = begin; i < end; ++i)
        {
            char* const start = out.reserve(256);
            char* p = start;
            if (ascii)
            {
                for (int a = 0; a < 3; ++a)
                {
                    if (a)
                        *p++ = ' ';
                    p = shifted ? format_number(p, points.world(i)[a])
                                : format_number(p, points.positions[i][a]);
                }
                if (points.has_colors())
                    for (std::uint8_t c :
                         {points.colors[i].r, points.colors[i].g, points.colors[i].b})
                    {
                        *p++ = ' ';
                        p = format_number(p, unsigned{c});
                    }
                if (points.has_normals())
                    for (int a = 0; a < 3; ++a)
                    {
                        *p++ = ' ';
                        p = format_number(p, points.normals[i][a]);
                    }
                if (points.has_intensity())
                {
                    *p++ = ' ';
                    p = format_number(p, points.intensity[i]);
                }
                if (lines)
                {
                    *p++ = ' ';
                    p = format_number(p, unsigned{line});
                }
                if (points.has_sample_index())
                {
                    *p++ = ' ';
                    p = format_number(p, unsigned{points.sample_index[i]});
                }
                if (points.has_line_breaks())
                {
                    *p++ = ' ';
                    *p++ = points.line_break[i] ? '1' : '0';
                }
                *p++ = '\n';
            }
            else
            {
                if (shifted)
                {
                    const Vec3d w = points.world(i);
                    for (int a = 0; a < 3; ++a)
                        p = store(p, w[a], swap);
                }
                else
                    for (int a = 0; a < 3; ++a)
                        p = store(p, points.positions[i][a], swap);
                if (points.has_colors())
                {
                    *p++ = static_cast<char>(points.colors[i].r);
                    *p++ = static_cast<char>(points.colors[i].g);
                    *p++ = static_cast<char>(points.colors[i].b);
                }
                if (points.has_normals())
                    for (int a = 0; a < 3; ++a)
                        p = store(p, points.normals[i][a], swap);
                if (points.has_intensity())
                    p = store(p, points.intensity[i], swap);
                if (lines)
                    p = store(p, line, swap);
                if (points.has_sample_index())
                    p = store(p, points.sample_index[i], swap);
                if (points.has_line_breaks())
                    *p++ = static_cast<char>(points.line_break[i] ? 1 : 0);
            }
            out.commit_bytes(static_cast<std::size_t>(p - start));
        }
        if (k % 256 == 0)
            report(options.progress, "write", begin, points.size());
    }
    for (const Face& f : faces)
    {
        char* const start = out.reserve(64);
        char* p = start;
        if (ascii)
        {
            *p++ = '3';
            for (auto v : f)
            {
                *p++ = ' ';
                p = format_number(p, unsigned{v});
            }
            *p++ = '\n';
        }
        else
        {
            *p++ = 3;
            for (auto v : f)
                p = store(p, v, swap);
        }
        out.commit_bytes(static_cast<std::size_t>(p - start));
    }
}

} // namespace colorsurf::io
