// SPDX-License-Identifier: MIT
#include "colorsurf/io/obj.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/cloud_builder.h"
#include "colorsurf/io/face_builder.h"
#include "colorsurf/io/text.h"

#include <algorithm>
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

constexpr std::size_t kProgressEvery = 1 << 16; // lines between progress reports

// Records that carry no geometry colorsurf keeps; skipped without a word.
bool is_ignored_keyword(std::string_view k)
{
    static constexpr std::string_view kIgnored[] = {
        "vt",       "vp",       "g",          "o",         "s",      "usemtl", "mtllib",
        "l",        "p",        "cstype",     "deg",       "curv",   "curv2",  "surf",
        "parm",     "trim",     "hole",       "end",       "mg",     "lod",    "bevel",
        "c_interp", "d_interp", "shadow_obj", "trace_obj", "maplib", "usemap"};
    for (auto name : kIgnored)
        if (k == name)
            return true;
    return false;
}

bool parse_int(std::string_view s, std::int64_t& v)
{
    if (!s.empty() && s.front() == '+')
        s.remove_prefix(1);
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && p == s.data() + s.size();
}

// One face corner: "v", "v/vt", "v//vn" or "v/vt/vn". vn is 0 when absent.
bool parse_corner(std::string_view token, std::int64_t& v, std::int64_t& vn)
{
    vn = 0;
    const std::size_t s1 = token.find('/');
    if (s1 == std::string_view::npos)
        return parse_int(token, v) && v != 0;
    if (!parse_int(token.substr(0, s1), v) || v == 0)
        return false;
    const std::string_view rest = token.substr(s1 + 1);
    const std::size_t s2 = rest.find('/');
    if (s2 == std::string_view::npos)
    {
        std::int64_t vt = 0;
        return parse_int(rest, vt); // v/vt: texture coordinates are not kept
    }
    std::int64_t vt = 0;
    if (s2 > 0 && !parse_int(rest.substr(0, s2), vt))
        return false;
    const std::string_view n = rest.substr(s2 + 1);
    return n.empty() || (parse_int(n, vn) && vn != 0);
}

// OBJ numbers from 1; negative numbers count back from the last record read (-1 = last).
std::int64_t resolve(std::int64_t index, std::size_t count)
{
    return index > 0 ? index - 1 : static_cast<std::int64_t>(count) + index;
}

} // namespace

Geometry read_obj(std::string_view data, const std::filesystem::path& source,
                  const ReadOptions& options, Diagnostics* diagnostics)
{
    Geometry g;
    ScanCloud& pts = g.points;
    LocalFrame frame(pts, options.shift_large_coordinates);
    FaceBuilder faces(g.faces, source, options, diagnostics);
    pts.positions.reserve(data.size() / 32);

    std::vector<float> raw_colors; // 3 per colored point, as read
    float color_max = 0;
    std::size_t colored = 0;
    std::vector<Vec3f> normals;              // vn records in file order
    std::vector<std::uint32_t> point_normal; // per stored point: vn record + 1, 0 = none
    bool faces_name_normals = false;
    std::size_t unknown = 0;
    std::string first_unknown;
    std::vector<std::int64_t> corners;
    std::vector<std::int64_t> corner_normals;

    LineCursor cursor(data);
    std::string_view line;
    while (cursor.next(line))
    {
        const std::size_t line_no = cursor.line_no();
        if (line_no % kProgressEvery == 0)
            report(options.progress, "read", cursor.offset(), data.size());
        std::string_view rest = line;
        const std::string_view key = take_word(rest);
        if (key.empty() || key.front() == '#')
            continue;
        if (key == "v")
        {
            double v[8];
            const NumberSplit split = split_numbers(rest, v, 7);
            bool ok = split.count == 3 || split.count == 4 || split.count == 6 || split.count == 7;
            std::string problem;
            if (!ok)
                problem = "expected 'v x y z' or 'v x y z r g b', got " + excerpt(line);
            else if (!frame.fits(v[0], v[1], v[2]))
                problem =
                    "expected finite coordinates (within the float range), got " + excerpt(line);
            else if (split.count >= 6)
                for (int c = 3; c < 6; ++c)
                    if (!(v[c] >= 0 && v[c] <= 255))
                        problem = "expected colors in 0..1 or 0..255, got " + excerpt(line);
            if (!problem.empty())
            {
                faces.reject(line_no, problem);
                faces.add_vertex(false);
                continue;
            }
            pts.positions.push_back(frame(v[0], v[1], v[2]));
            point_normal.push_back(0);
            faces.add_vertex(true);
            if (split.count >= 6)
            {
                ++colored;
                for (int c = 3; c < 6; ++c)
                {
                    raw_colors.push_back(static_cast<float>(v[c]));
                    color_max = std::max(color_max, static_cast<float>(v[c]));
                }
            }
            continue;
        }
        if (key == "vn")
        {
            double v[4];
            const NumberSplit split = split_numbers(rest, v, 3);
            if (split.count != 3 ||
                !(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2])))
            {
                faces.reject(line_no,
                             "expected 'vn x y z' with finite numbers, got " + excerpt(line));
                normals.emplace_back(0.0f, 0.0f, 0.0f); // keeps the numbering of later vn
                continue;
            }
            Vec3f n(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
            if (n.norm() > 0)
                n.normalize();
            normals.push_back(n);
            continue;
        }
        if (key == "f")
        {
            corners.clear();
            corner_normals.clear();
            bool ok = true;
            std::string_view token;
            while (ok && !(token = take_word(rest)).empty())
            {
                std::int64_t v = 0, vn = 0;
                if (!parse_corner(token, v, vn))
                {
                    faces.reject(line_no, "face: expected a corner 'v', 'v/vt', 'v//vn' or "
                                          "'v/vt/vn' with non-zero indices, got " +
                                              excerpt(token));
                    ok = false;
                    break;
                }
                const std::int64_t at = resolve(v, faces.file_vertex_count());
                if (at < 0 || at >= static_cast<std::int64_t>(faces.file_vertex_count()))
                {
                    faces.reject(line_no,
                                 "face: vertex index " + std::to_string(v) + " is out of range (" +
                                     std::to_string(faces.file_vertex_count()) + " vertices)");
                    ok = false;
                    break;
                }
                corners.push_back(at);
                if (vn != 0)
                {
                    const std::int64_t n = resolve(vn, normals.size());
                    if (n < 0 || n >= static_cast<std::int64_t>(normals.size()))
                    {
                        faces.reject(line_no, "face: normal index " + std::to_string(vn) +
                                                  " is out of range (" +
                                                  std::to_string(normals.size()) + " normals)");
                        ok = false;
                        break;
                    }
                    corner_normals.push_back(n + 1);
                }
                else
                    corner_normals.push_back(0);
            }
            if (!ok || !faces.add_polygon(corners, line_no, "face"))
                continue;
            for (std::size_t k = 0; k < corners.size(); ++k)
            {
                if (corner_normals[k] == 0)
                    continue;
                faces_name_normals = true;
                std::uint32_t& slot = point_normal[faces.point_of(corners[k])];
                if (slot == 0)
                    slot = static_cast<std::uint32_t>(corner_normals[k]);
            }
            continue;
        }
        if (is_ignored_keyword(key))
            continue;
        if (unknown++ == 0)
            first_unknown = ParseError(source, line_no, excerpt(key)).what();
    }

    pts.end_line();
    if (unknown > 0)
        warn(diagnostics, std::to_string(unknown) +
                              " line(s) with an unknown keyword ignored; first: " + first_unknown);
    faces.finish();

    if (colored == pts.size() && colored > 0)
    {
        // 0..1 unless a value exceeds 1 (see read_obj's documentation).
        const float scale = color_max > 1.0f ? 1.0f : 255.0f;
        pts.colors.reserve(colored);
        auto byte = [scale](float v)
        { return static_cast<std::uint8_t>(std::lround(std::fmin(v * scale, 255.0f))); };
        for (std::size_t i = 0; i < raw_colors.size(); i += 3)
            pts.colors.push_back(
                {byte(raw_colors[i]), byte(raw_colors[i + 1]), byte(raw_colors[i + 2])});
    }
    else if (colored > 0)
        warn(diagnostics, source.string() + ": colors dropped: only " + std::to_string(colored) +
                              " of " + std::to_string(pts.size()) + " vertices have one");

    bool all_named = faces_name_normals;
    for (std::uint32_t slot : point_normal)
        all_named = all_named && slot != 0;
    if (all_named && !pts.empty())
    {
        pts.normals.reserve(pts.size());
        for (std::uint32_t slot : point_normal)
            pts.normals.push_back(normals[slot - 1]);
    }
    else if (!normals.empty() && normals.size() == pts.size() &&
             faces.file_vertex_count() == pts.size())
        pts.normals = std::move(normals);
    else if (!normals.empty())
        warn(diagnostics, source.string() + ": normals dropped: " + std::to_string(normals.size()) +
                              " vn records do not cover the " + std::to_string(pts.size()) +
                              " vertices");

    if (pts.empty())
        warn(diagnostics, source.string() + ": holds no points");
    report(options.progress, "read", data.size(), data.size());
    return g;
}

namespace
{

char* put_index(char* p, std::uint32_t v)
{
    return format_number(p, static_cast<std::uint64_t>(v) + 1);
}

} // namespace

void write_obj(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
               const WriteOptions& options)
{
    const UnitColorText& unit = unit_color_text();
    const bool shifted = !points.origin.isZero();
    out.write("# written by colorsurf: " + std::to_string(points.size()) + " vertices, " +
              std::to_string(faces.size()) + " faces\n");
    const std::size_t n = points.size();
    for (std::size_t i = 0; i < n; ++i)
    {
        char* const start = out.reserve(256);
        char* p = start;
        *p++ = 'v';
        for (int a = 0; a < 3; ++a)
        {
            *p++ = ' ';
            p = shifted ? format_number(p, points.world(i)[a])
                        : format_number(p, points.positions[i][a]);
        }
        if (points.has_colors())
        {
            const Rgb8 c = points.colors[i];
            for (std::uint8_t v : {c.r, c.g, c.b})
            {
                *p++ = ' ';
                p = unit.put(p, v);
            }
        }
        *p++ = '\n';
        out.commit_bytes(static_cast<std::size_t>(p - start));
        if (i % kProgressEvery == 0)
            report(options.progress, "write", i, n);
    }
    if (points.has_normals())
        for (std::size_t i = 0; i < n; ++i)
        {
            char* const start = out.reserve(128);
            char* p = start;
            *p++ = 'v';
            *p++ = 'n';
            for (int a = 0; a < 3; ++a)
            {
                *p++ = ' ';
                p = format_number(p, points.normals[i][a]);
            }
            *p++ = '\n';
            out.commit_bytes(static_cast<std::size_t>(p - start));
        }
    for (const Face& f : faces)
    {
        char* const start = out.reserve(128);
        char* p = start;
        *p++ = 'f';
        for (std::uint32_t v : f)
        {
            *p++ = ' ';
            p = put_index(p, v);
            if (points.has_normals())
            {
                *p++ = '/';
                *p++ = '/';
                p = put_index(p, v);
            }
        }
        *p++ = '\n';
        out.commit_bytes(static_cast<std::size_t>(p - start));
    }
    report(options.progress, "write", n, n);
}

} // namespace colorsurf::io
