// SPDX-License-Identifier: MIT
#include "colorsurf/io/off.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/cloud_builder.h"
#include "colorsurf/io/face_builder.h"
#include "colorsurf/io/text.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace colorsurf::io
{

namespace
{

constexpr std::size_t kProgressEvery = 1 << 16;
constexpr std::size_t kMaxColumns = 16; // x y z, normal, r g b a, s t: 12 at most

bool parse_double(std::string_view s, double& v)
{
    if (!s.empty() && s.front() == '+')
        s.remove_prefix(1);
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && p == s.data() + s.size();
}

bool parse_count(std::string_view s, std::int64_t& v)
{
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && p == s.data() + s.size() && v >= 0;
}

bool written_as_float(std::string_view token)
{
    return token.find_first_of(".eE") != std::string_view::npos;
}

struct Layout
{
    bool colors = false;  // C prefix
    bool normals = false; // N prefix
    bool texture = false; // ST prefix
};

// "[ST][C][N]OFF"; false for other keywords (4OFF, nOFF: other dimensions).
bool parse_keyword(std::string_view word, Layout& layout)
{
    if (word.substr(0, 2) == "ST")
    {
        layout.texture = true;
        word.remove_prefix(2);
    }
    if (!word.empty() && word.front() == 'C')
    {
        layout.colors = true;
        word.remove_prefix(1);
    }
    if (!word.empty() && word.front() == 'N')
    {
        layout.normals = true;
        word.remove_prefix(1);
    }
    return word == "OFF";
}

} // namespace

Geometry read_off(std::string_view data, const std::filesystem::path& source,
                  const ReadOptions& options, Diagnostics* diagnostics)
{
    Geometry g;
    ScanCloud& pts = g.points;
    LocalFrame frame(pts, options.shift_large_coordinates);
    FaceBuilder faces(g.faces, source, options, diagnostics);
    LineCursor cursor(data);
    std::string_view line;
    std::vector<std::string_view> words;
    std::size_t n = 0;
    // The next line with words before any '#' comment; false at the end of the file.
    auto next = [&]
    {
        while (cursor.next(line))
            if ((n = split_words(line.substr(0, line.find('#')), words)) > 0)
                return true;
        return false;
    };

    if (!next())
        throw ParseError(source, cursor.line_no(), "expected 'OFF' or 'COFF', the file is empty");
    Layout layout;
    std::size_t at = 0; // words of the current line already used
    if (words[0].find("OFF") != std::string_view::npos)
    {
        if (!parse_keyword(words[0], layout))
            throw ParseError(source, cursor.line_no(),
                             "expected OFF, COFF, NOFF or CNOFF (3D, no dimension prefix), got " +
                                 excerpt(words[0]));
        at = 1;
        if (n == 1)
        {
            if (!next())
                throw ParseError(source, cursor.line_no(),
                                 "expected 'vertices faces edges' counts, the file ends");
            at = 0;
        }
    }
    std::int64_t vertex_count = 0, face_count = 0;
    if (n - at < 2 || !parse_count(words[at], vertex_count) ||
        !parse_count(words[at + 1], face_count))
        throw ParseError(source, cursor.line_no(),
                         "expected 'vertices faces edges' counts, got " + excerpt(line));
    // Each record takes at least two bytes: a larger count is a corrupt header.
    if (static_cast<std::uint64_t>(vertex_count) > data.size() ||
        static_cast<std::uint64_t>(face_count) > data.size())
        throw ParseError(source, cursor.line_no(),
                         "counts " + std::to_string(vertex_count) + " " +
                             std::to_string(face_count) + " exceed what the file's " +
                             std::to_string(data.size()) + " bytes can hold");

    pts.positions.reserve(static_cast<std::size_t>(vertex_count));
    if (layout.normals)
        pts.normals.reserve(static_cast<std::size_t>(vertex_count));
    std::vector<float> raw_colors;
    bool over_one = false, float_text = false;
    std::size_t columns = 0, first_line = 0;
    const std::size_t fixed = 3 + (layout.normals ? 3 : 0) + (layout.texture ? 2 : 0);
    for (std::int64_t v = 0; v < vertex_count; ++v)
    {
        if (!next())
            throw ParseError(source, cursor.line_no(),
                             "expected " + std::to_string(vertex_count) +
                                 " vertices, the file ends after " + std::to_string(v));
        const std::size_t line_no = cursor.line_no();
        if (line_no % kProgressEvery == 0)
            report(options.progress, "read", cursor.offset(), data.size());
        const std::string where = "vertex " + std::to_string(v);
        auto bad = [&](const std::string& message)
        {
            faces.reject(line_no, where + ": " + message);
            faces.add_vertex(false);
        };
        if (columns == 0)
        {
            const std::size_t extra = n >= fixed ? n - fixed : 0;
            const bool ok = n >= fixed && (extra == 3 || extra == 4 || (!layout.colors && !extra));
            if (!ok)
            {
                bad("expected " + std::to_string(fixed) + (layout.colors ? " + 3 or 4" : "") +
                    " numbers, got " + std::to_string(n) + ": " + excerpt(line));
                continue;
            }
            columns = n;
            first_line = line_no;
        }
        else if (n != columns)
        {
            bad("expected " + std::to_string(columns) + " numbers as on line " +
                std::to_string(first_line) + ", got " + std::to_string(n) + ": " + excerpt(line));
            continue;
        }
        double values[kMaxColumns];
        std::size_t k = 0;
        while (k < n && parse_double(words[k], values[k]))
            ++k;
        if (k < n)
        {
            bad("expected a number, got " + excerpt(words[k]));
            continue;
        }
        if (!frame.fits(values[0], values[1], values[2]))
        {
            bad("expected finite coordinates (within the float range), got " + excerpt(line));
            continue;
        }
        const std::size_t c0 = 3 + (layout.normals ? 3 : 0);
        const bool colored = columns > fixed;
        if (colored)
        {
            bool in_range = true;
            for (std::size_t c = c0; c < c0 + 3; ++c)
                in_range = in_range && values[c] >= 0 && values[c] <= 255;
            if (!in_range)
            {
                bad("expected colors in 0..255 or 0..1, got " + excerpt(line));
                continue;
            }
            for (std::size_t c = c0; c < c0 + 3; ++c)
            {
                raw_colors.push_back(static_cast<float>(values[c]));
                over_one = over_one || values[c] > 1;
                float_text = float_text || written_as_float(words[c]);
            }
        }
        pts.positions.push_back(frame(values[0], values[1], values[2]));
        if (layout.normals)
        {
            Vec3f nv(static_cast<float>(values[3]), static_cast<float>(values[4]),
                     static_cast<float>(values[5]));
            if (!nv.allFinite())
                nv.setZero();
            else if (nv.norm() > 0)
                nv.normalize();
            pts.normals.push_back(nv);
        }
        faces.add_vertex(true);
    }

    std::vector<std::int64_t> corners;
    for (std::int64_t f = 0; f < face_count; ++f)
    {
        if (!next())
            throw ParseError(source, cursor.line_no(),
                             "expected " + std::to_string(face_count) +
                                 " faces, the file ends after " + std::to_string(f));
        const std::size_t line_no = cursor.line_no();
        if (line_no % kProgressEvery == 0)
            report(options.progress, "read", cursor.offset(), data.size());
        std::int64_t corner_count = 0;
        if (!parse_count(words[0], corner_count) || corner_count > static_cast<std::int64_t>(n) - 1)
        {
            faces.reject(line_no, "face " + std::to_string(f) +
                                      ": expected 'n i0 ... i(n-1)', got " + excerpt(line));
            continue;
        }
        corners.clear();
        bool ok = true;
        for (std::int64_t k = 1; k <= corner_count && ok; ++k)
        {
            std::int64_t index = 0;
            const std::string_view w = words[k];
            const auto [p, ec] = std::from_chars(w.data(), w.data() + w.size(), index);
            ok = ec == std::errc() && p == w.data() + w.size();
            corners.push_back(index);
        }
        if (!ok)
        {
            faces.reject(line_no, "face " + std::to_string(f) +
                                      ": expected integer vertex indices, got " + excerpt(line));
            continue;
        }
        faces.add_polygon(corners, line_no, "face " + std::to_string(f));
    }
    std::size_t trailing = 0;
    while (next())
        ++trailing;
    if (trailing > 0)
        warn(diagnostics, source.string() + ": " + std::to_string(trailing) +
                              " line(s) after the last face ignored");
    faces.finish();
    pts.end_line();

    if (!raw_colors.empty() && raw_colors.size() == 3 * pts.size())
    {
        const float scale = over_one || !float_text ? 1.0f : 255.0f;
        pts.colors.reserve(pts.size());
        auto byte = [scale](float v)
        { return static_cast<std::uint8_t>(std::lround(std::fmin(v * scale, 255.0f))); };
        for (std::size_t i = 0; i < raw_colors.size(); i += 3)
            pts.colors.push_back(
                {byte(raw_colors[i]), byte(raw_colors[i + 1]), byte(raw_colors[i + 2])});
    }
    if (pts.empty())
        warn(diagnostics, source.string() + ": holds no points");
    report(options.progress, "read", data.size(), data.size());
    return g;
}

void write_off(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
               const WriteOptions& options)
{
    const bool shifted = !points.origin.isZero();
    std::string header = points.has_colors() ? "C" : "";
    header += points.has_normals() ? "NOFF\n" : "OFF\n";
    header += "# written by colorsurf\n" + std::to_string(points.size()) + " " +
              std::to_string(faces.size()) + " 0\n";
    out.write(header);
    const std::size_t n = points.size();
    for (std::size_t i = 0; i < n; ++i)
    {
        char* const start = out.reserve(256);
        char* p = start;
        for (int a = 0; a < 3; ++a)
        {
            if (a > 0)
                *p++ = ' ';
            p = shifted ? format_number(p, points.world(i)[a])
                        : format_number(p, points.positions[i][a]);
        }
        if (points.has_normals())
            for (int a = 0; a < 3; ++a)
            {
                *p++ = ' ';
                p = format_number(p, points.normals[i][a]);
            }
        if (points.has_colors())
        {
            const Rgb8 c = points.colors[i];
            for (std::uint8_t v : {c.r, c.g, c.b})
            {
                *p++ = ' ';
                p = format_number(p, unsigned{v});
            }
            std::memcpy(p, " 255", 4);
            p += 4;
        }
        *p++ = '\n';
        out.commit_bytes(static_cast<std::size_t>(p - start));
        if (i % kProgressEvery == 0)
            report(options.progress, "write", i, n);
    }
    for (const Face& f : faces)
    {
        char* const start = out.reserve(64);
        char* p = start;
        *p++ = '3';
        for (std::uint32_t v : f)
        {
            *p++ = ' ';
            p = format_number(p, unsigned{v});
        }
        *p++ = '\n';
        out.commit_bytes(static_cast<std::size_t>(p - start));
    }
    report(options.progress, "write", n, n);
}

} // namespace colorsurf::io
