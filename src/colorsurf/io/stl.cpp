// SPDX-License-Identifier: MIT
#include "colorsurf/io/stl.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/cloud_builder.h"
#include "colorsurf/io/face_builder.h"
#include "colorsurf/io/text.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

namespace colorsurf::io
{

namespace
{

constexpr std::size_t kHeaderSize = 80;
constexpr std::size_t kPrefixSize = 84; // header + uint32 triangle count
constexpr std::size_t kRecordSize = 50; // normal, 3 vertices (12 floats) + uint16 attribute
constexpr std::size_t kProgressEvery = 1 << 16;
constexpr std::string_view kOriginTag = "colorsurf origin ";
static_assert(std::endian::native == std::endian::little, "binary STL is little endian");

std::uint32_t bits_of(float v)
{
    return std::bit_cast<std::uint32_t>(v + 0.0f); // -0 + 0 = +0, so -0 and +0 merge
}

struct PositionKey
{
    std::uint32_t x, y, z;
    friend bool operator==(const PositionKey&, const PositionKey&) = default;
};

struct PositionHash
{
    std::size_t operator()(const PositionKey& k) const
    {
        std::uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
        h ^= (h >> 29) ^ (k.y * 0xBF58476D1CE4E5B9ull);
        h ^= (h >> 31) ^ (k.z * 0x94D049BB133111EBull);
        return static_cast<std::size_t>(h ^ (h >> 32));
    }
};

// 5-bit channel <-> 8 bits. Decoding repeats the high bits ((v << 3) | (v >> 2)), so 31 is 255;
// encoding picks the level that decodes nearest, so no channel is more than 4 off.
std::uint8_t decode5(unsigned v)
{
    return static_cast<std::uint8_t>((v << 3) | (v >> 2));
}

unsigned encode5(std::uint8_t c)
{
    unsigned best = 0;
    for (unsigned v = 1; v < 32; ++v)
        if (std::abs(int{decode5(v)} - int{c}) < std::abs(int{decode5(best)} - int{c}))
            best = v;
    return best;
}

bool eq_nocase(std::string_view a, std::string_view b)
{
    return a.size() == b.size() && starts_with_nocase(a, b);
}

// Collects triangles, merging vertices whose local float coordinates are bitwise equal.
class Merger
{
public:
    Merger(Geometry& g, const std::filesystem::path& source, const ReadOptions& options,
           Diagnostics* diagnostics)
        : g_(g)
        , frame_(g.points, options.shift_large_coordinates)
        , faces_(g.faces, source, options, diagnostics)
    {
    }

    /// Adds a triangle of world coordinates with an optional color; never fails.
    void add(const std::array<Vec3d, 3>& corners, const Rgb8* color, std::size_t line,
             std::string_view where, std::size_t index)
    {
        // Each corner against the origin the ones before it fixed.
        std::array<Vec3f, 3> local;
        for (int k = 0; k < 3; ++k)
        {
            const Vec3d& c = corners[k];
            if (!frame_.fits(c.x(), c.y(), c.z()))
            {
                faces_.reject(line, std::string(where) + " " + std::to_string(index) +
                                        ": a vertex beyond the float range");
                return;
            }
            local[k] = frame_(c.x(), c.y(), c.z());
        }
        Face f{};
        for (int k = 0; k < 3; ++k)
            f[k] = vertex(local[k], color);
        faces_.add_triangle(f, line, where, index);
    }
    void reserve(std::size_t triangles)
    {
        index_.reserve(triangles / 2 + 16);
        g_.points.positions.reserve(triangles / 2 + 16);
        g_.faces.reserve(triangles);
    }
    const FaceBuilder& faces() const { return faces_; }
    void finish(bool any_color)
    {
        faces_.finish();
        g_.points.end_line();
        if (any_color)
            g_.points.colors = std::move(colors_);
    }

private:
    std::uint32_t vertex(const Vec3f& p, const Rgb8* color)
    {
        const PositionKey key{bits_of(p.x()), bits_of(p.y()), bits_of(p.z())};
        auto [it, inserted] =
            index_.try_emplace(key, static_cast<std::uint32_t>(g_.points.positions.size()));
        if (inserted)
        {
            g_.points.positions.push_back(p);
            colors_.push_back(color ? *color : Rgb8{255, 255, 255});
            colored_.push_back(color != nullptr);
        }
        else if (color && !colored_[it->second])
        {
            colors_[it->second] = *color; // the first colored face using the vertex wins
            colored_[it->second] = true;
        }
        return it->second;
    }

    Geometry& g_;
    LocalFrame frame_;
    FaceBuilder faces_;
    std::unordered_map<PositionKey, std::uint32_t, PositionHash> index_;
    std::vector<Rgb8> colors_;
    std::vector<bool> colored_;
};

bool looks_binary(std::string_view data)
{
    if (data.size() >= kPrefixSize)
    {
        std::uint32_t n = 0;
        std::memcpy(&n, data.data() + kHeaderSize, 4);
        if ((data.size() - kPrefixSize) / kRecordSize == n &&
            (data.size() - kPrefixSize) % kRecordSize == 0)
            return true;
    }
    std::size_t i = 0;
    while (i < data.size() && (is_space(data[i]) || data[i] == '\n'))
        ++i;
    if (!starts_with_nocase(data.substr(i), "solid"))
        return true;
    // "solid" but the wrong size: ascii, unless control bytes show binary data.
    for (std::size_t k = 0; k < std::min<std::size_t>(data.size(), 512); ++k)
    {
        const auto c = static_cast<unsigned char>(data[k]);
        if (c < 32 && c != '\n' && !is_space(static_cast<char>(c)))
            return true;
    }
    return false;
}

Geometry read_ascii(std::string_view data, const std::filesystem::path& source,
                    const ReadOptions& options, Diagnostics* diagnostics)
{
    Geometry g;
    Merger merger(g, source, options, diagnostics);
    merger.reserve(data.size() / 256);
    enum class State
    {
        Solid,  // expect "solid"
        Facet,  // expect "facet normal" or "endsolid"
        Loop,   // expect "outer loop"
        Vertex, // expect "vertex" or "endloop"
        End,    // expect "endfacet"
    };
    State state = State::Solid;
    bool skipping = false; // lenient: inside a bad facet, up to its endfacet
    std::size_t facet = 0;
    std::size_t facet_line = 0;
    std::vector<Vec3d> corners;
    LineCursor cursor(data);
    std::string_view line;
    auto where = [&] { return "facet " + std::to_string(facet - 1); };
    auto bad = [&](const std::string& message)
    {
        merger.faces().reject(cursor.line_no(), message);
        if (state != State::Solid && state != State::Facet)
            skipping = true;
    };
    while (cursor.next(line))
    {
        if (cursor.line_no() % kProgressEvery == 0)
            report(options.progress, "read", cursor.offset(), data.size());
        std::string_view rest = line;
        const std::string_view key = take_word(rest);
        if (key.empty())
            continue;
        if (skipping)
        {
            if (eq_nocase(key, "endfacet"))
            {
                skipping = false;
                state = State::Facet;
            }
            else if (eq_nocase(key, "endsolid"))
            {
                skipping = false;
                state = State::Solid;
            }
            continue;
        }
        switch (state)
        {
        case State::Solid:
            if (eq_nocase(key, "solid"))
                state = State::Facet;
            else
                bad("expected 'solid <name>', got " + excerpt(line));
            break;
        case State::Facet:
            if (eq_nocase(key, "facet"))
            {
                state = State::Loop;
                corners.clear();
                facet_line = cursor.line_no();
                ++facet;
            }
            else if (eq_nocase(key, "endsolid"))
                state = State::Solid;
            else
                bad("expected 'facet normal nx ny nz' or 'endsolid', got " + excerpt(line));
            break;
        case State::Loop:
            if (eq_nocase(key, "outer") && eq_nocase(take_word(rest), "loop"))
                state = State::Vertex;
            else
                bad(where() + ": expected 'outer loop', got " + excerpt(line));
            break;
        case State::Vertex:
            if (eq_nocase(key, "vertex"))
            {
                double v[4];
                const NumberSplit split = split_numbers(rest, v, 3);
                if (split.count != 3 ||
                    !(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2])))
                    bad(where() + ": expected 'vertex x y z' with finite numbers, got " +
                        excerpt(line));
                else
                    corners.emplace_back(v[0], v[1], v[2]);
            }
            else if (eq_nocase(key, "endloop"))
            {
                if (corners.size() < 3)
                    bad(where() + ": expected 3 vertices before 'endloop', got " +
                        std::to_string(corners.size()));
                else
                    state = State::End;
            }
            else
                bad(where() + ": expected 'vertex x y z' or 'endloop', got " + excerpt(line));
            break;
        case State::End:
            if (eq_nocase(key, "endfacet"))
            {
                for (std::size_t k = 1; k + 1 < corners.size(); ++k)
                    merger.add({corners[0], corners[k], corners[k + 1]}, nullptr, facet_line,
                               "facet", facet - 1);
                state = State::Facet;
            }
            else
                bad(where() + ": expected 'endfacet', got " + excerpt(line));
            break;
        }
    }
    if (state != State::Solid && state != State::Facet && !skipping)
        merger.faces().reject(cursor.line_no(), "the file ends inside " + where());
    else if (state == State::Facet)
        warn(diagnostics, source.string() + ": no 'endsolid' at the end");
    merger.finish(false);
    return g;
}

// The origin write_stl names in the header ("colorsurf origin x y z"), or zero.
Vec3d header_origin(std::string_view header)
{
    const std::size_t at = header.find(kOriginTag);
    if (at == std::string_view::npos)
        return Vec3d::Zero();
    std::string_view rest = header.substr(at + kOriginTag.size());
    rest = rest.substr(0, rest.find(';'));
    double v[4];
    if (split_numbers(rest, v, 3).count != 3 ||
        !(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2])))
        return Vec3d::Zero();
    return {v[0], v[1], v[2]};
}

Geometry read_binary(std::string_view data, const std::filesystem::path& source,
                     const ReadOptions& options, Diagnostics* diagnostics)
{
    if (data.size() < kPrefixSize)
        throw ParseError(source, 0,
                         "binary STL: the file has " + std::to_string(data.size()) +
                             " bytes, fewer than the 84 of header and triangle count");
    const char* const base = data.data();
    const std::string_view full_header(base, kHeaderSize);
    const std::string_view text_header(
        base, static_cast<std::size_t>(std::find(base, base + kHeaderSize, '\0') - base));
    std::uint32_t claimed = 0;
    std::memcpy(&claimed, base + kHeaderSize, 4);
    const std::size_t present = (data.size() - kPrefixSize) / kRecordSize;

    Geometry g;
    const Vec3d origin = header_origin(text_header);
    if (options.shift_large_coordinates)
        g.points.origin = origin; // before the Merger, so its LocalFrame keeps it
    Merger merger(g, source, options, diagnostics);

    // Materialise Magics: "COLOR=" and 4 bytes r g b a of the object color in the header.
    const std::size_t magics = full_header.find("COLOR=");
    const bool materialise = magics != std::string_view::npos && magics + 10 <= kHeaderSize;
    Rgb8 object_color{255, 255, 255};
    if (materialise)
        object_color = {static_cast<std::uint8_t>(base[magics + 6]),
                        static_cast<std::uint8_t>(base[magics + 7]),
                        static_cast<std::uint8_t>(base[magics + 8])};

    std::size_t count = claimed;
    if (present < claimed)
    {
        merger.faces().reject(0, "triangle " + std::to_string(present) +
                                     ": the file ends inside it (the header claims " +
                                     std::to_string(claimed) + " triangles, the data holds " +
                                     std::to_string(present) + ")");
        count = present;
    }
    else if (const std::size_t extra = data.size() - kPrefixSize - kRecordSize * count; extra > 0)
        warn(diagnostics, source.string() + ": " + std::to_string(extra) +
                              " bytes after the last triangle ignored");

    merger.reserve(count);
    bool any_color = false;
    for (std::size_t t = 0; t < count; ++t)
    {
        if (t % kProgressEvery == 0)
            report(options.progress, "read", kPrefixSize + t * kRecordSize, data.size());
        const char* r = base + kPrefixSize + t * kRecordSize;
        float f[12];
        std::memcpy(f, r, sizeof f);
        std::uint16_t attribute = 0;
        std::memcpy(&attribute, r + 48, 2);
        bool finite = true;
        for (int k = 3; k < 12; ++k)
            finite = finite && std::isfinite(f[k]);
        if (!finite)
        {
            merger.faces().reject(0, "triangle " + std::to_string(t) +
                                         ": expected finite vertex coordinates");
            continue;
        }
        const std::array<Vec3d, 3> corners{origin + Vec3d(f[3], f[4], f[5]),
                                           origin + Vec3d(f[6], f[7], f[8]),
                                           origin + Vec3d(f[9], f[10], f[11])};
        Rgb8 color;
        const Rgb8* has_color = nullptr;
        const unsigned low = attribute & 31u, mid = (attribute >> 5) & 31u,
                       high = (attribute >> 10) & 31u;
        if (materialise)
        {
            color = (attribute & 0x8000u) ? object_color
                                          : Rgb8{decode5(low), decode5(mid), decode5(high)};
            has_color = &color;
        }
        else if (attribute & 0x8000u)
        {
            color = {decode5(high), decode5(mid), decode5(low)};
            has_color = &color;
        }
        any_color = any_color || has_color;
        merger.add(corners, has_color, 0, "triangle", t);
    }
    merger.finish(any_color);
    return g;
}

} // namespace

Geometry read_stl(std::string_view data, const std::filesystem::path& source,
                  const ReadOptions& options, Diagnostics* diagnostics)
{
    Geometry g = looks_binary(data) ? read_binary(data, source, options, diagnostics)
                                    : read_ascii(data, source, options, diagnostics);
    if (g.points.empty())
        warn(diagnostics, source.string() + ": holds no triangles");
    report(options.progress, "read", data.size(), data.size());
    return g;
}

namespace
{

// Unit normal of a triangle, or zero when it is degenerate.
Vec3f facet_normal(const Vec3d& a, const Vec3d& b, const Vec3d& c)
{
    const Vec3d n = (b - a).cross(c - a);
    const double len = n.norm();
    if (!(len > 0) || !std::isfinite(len))
        return Vec3f::Zero();
    return (n / len).cast<float>();
}

void write_ascii(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
                 const WriteOptions& options)
{
    const bool shifted = !points.origin.isZero();
    out.write("solid colorsurf\n");
    for (std::size_t f = 0; f < faces.size(); ++f)
    {
        const Face& face = faces[f];
        const std::array<Vec3d, 3> w{points.world(face[0]), points.world(face[1]),
                                     points.world(face[2])};
        const Vec3f n = facet_normal(w[0], w[1], w[2]);
        char* const start = out.reserve(512);
        char* p = start;
        auto put = [&p](std::string_view s)
        {
            std::memcpy(p, s.data(), s.size());
            p += s.size();
        };
        put("  facet normal");
        for (int a = 0; a < 3; ++a)
        {
            *p++ = ' ';
            p = format_number(p, n[a]);
        }
        put("\n    outer loop\n");
        for (int k = 0; k < 3; ++k)
        {
            put("      vertex");
            for (int a = 0; a < 3; ++a)
            {
                *p++ = ' ';
                p = shifted ? format_number(p, w[k][a])
                            : format_number(p, points.positions[face[k]][a]);
            }
            *p++ = '\n';
        }
        put("    endloop\n  endfacet\n");
        out.commit_bytes(static_cast<std::size_t>(p - start));
        if (f % kProgressEvery == 0)
            report(options.progress, "write", f, faces.size());
    }
    out.write("endsolid colorsurf\n");
}

void write_binary(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
                  const WriteOptions& options)
{
    // The header names the rounded origin the float coordinates are relative to, when it fits.
    std::string header = "colorsurf binary STL";
    Vec3d origin = Vec3d::Zero();
    if (!points.origin.isZero())
    {
        const Vec3d rounded = points.origin.array().round();
        std::string tag(kOriginTag);
        char number[32];
        for (int a = 0; a < 3; ++a)
        {
            if (a > 0)
                tag += ' ';
            tag.append(number, format_number(number, rounded[a]));
        }
        if (tag.size() <= kHeaderSize)
        {
            header = tag;
            origin = rounded;
        }
    }
    if (points.has_colors() && header.size() + 22 <= kHeaderSize)
        header += "; VisCAM face colors";
    header.resize(kHeaderSize, '\0');
    out.write(header);
    const auto count = static_cast<std::uint32_t>(faces.size());
    out.write(&count, 4);

    std::array<std::uint8_t, 256> level{};
    for (unsigned c = 0; c < 256; ++c)
        level[c] = static_cast<std::uint8_t>(encode5(static_cast<std::uint8_t>(c)));
    for (std::size_t f = 0; f < faces.size(); ++f)
    {
        const Face& face = faces[f];
        std::array<Vec3d, 3> w{};
        for (int k = 0; k < 3; ++k)
            w[k] = points.world(face[k]) - origin;
        const Vec3f n = facet_normal(w[0], w[1], w[2]);
        float values[12] = {n.x(), n.y(), n.z()};
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a)
                values[3 + 3 * k + a] =
                    origin.isZero() ? points.positions[face[k]][a] : static_cast<float>(w[k][a]);
        std::uint16_t attribute = 0;
        if (points.has_colors())
        {
            const Rgb8 c = face_color(points.colors, face);
            attribute =
                static_cast<std::uint16_t>(0x8000u | (unsigned{level[c.r]} << 10) |
                                           (unsigned{level[c.g]} << 5) | unsigned{level[c.b]});
        }
        char* const p = out.reserve(kRecordSize);
        std::memcpy(p, values, sizeof values);
        std::memcpy(p + 48, &attribute, 2);
        out.commit_bytes(kRecordSize);
        if (f % kProgressEvery == 0)
            report(options.progress, "write", f, faces.size());
    }
}

} // namespace

void write_stl(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
               const WriteOptions& options)
{
    if (options.encoding == Encoding::Ascii)
        write_ascii(points, faces, out, options);
    else
        write_binary(points, faces, out, options);
    report(options.progress, "write", faces.size(), faces.size());
}

} // namespace colorsurf::io
