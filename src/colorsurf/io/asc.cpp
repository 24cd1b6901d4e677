// SPDX-License-Identifier: MIT
#include "colorsurf/io/asc.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/cloud_builder.h"
#include "colorsurf/io/text.h"

#include <cmath>
#include <optional>
#include <string>

namespace colorsurf::io
{

namespace
{

constexpr std::size_t kProgressEvery = 1 << 16; // lines between progress reports

bool is_sendscan(std::string_view line, bool& well_formed)
{
    if (!starts_with_nocase(line, "sendscan"))
        return false;
    const std::string_view rest = trim(line.substr(8));
    well_formed = true;
    for (char c : rest)
        well_formed = well_formed && c >= '0' && c <= '9';
    return true;
}

bool has_digit(std::string_view line)
{
    for (char c : line)
        if (c >= '0' && c <= '9')
            return true;
    return false;
}

constexpr int kMaxColumns = 7; // x y z i r g b

std::string count_text(int count)
{
    if (count < 0)
        return "a non-number";
    if (count > kMaxColumns) // split_numbers stops reading at one more than it was asked for
        return "more than " + std::to_string(kMaxColumns) + " numbers";
    return std::to_string(count) + " numbers";
}

} // namespace

ScanCloud read_asc(std::string_view text, const std::filesystem::path& source,
                   const ReadOptions& options, Diagnostics* diagnostics)
{
    ScanCloud cloud;
    LocalFrame frame(cloud, options.shift_large_coordinates);
    ColorCollector colors;
    cloud.positions.reserve(text.size() / 24);

    int columns = 0;                   // fixed by the first point: 3, 4, 6 or 7
    std::optional<bool> decimal_comma; // "1,5;2,5;3,5": decided by the first data line
    std::size_t first_line = 0;        // where the first point stood, for messages
    bool header_seen = false;
    LineCursor cursor(text);
    std::string_view line;

    // A bad line is fatal unless lenient; lenient skips it and says so.
    auto reject = [&](const std::string& message)
    {
        if (!options.lenient)
            throw ParseError(source, cursor.line_no(), message);
        if (diagnostics)
            diagnostics->skip(ParseError(source, cursor.line_no(), message).what());
    };

    while (cursor.next(line))
    {
        if (cursor.line_no() % kProgressEvery == 0)
            report(options.progress, "read", cursor.offset(), text.size());
        std::size_t start = 0;
        while (start < line.size() && is_space(line[start]))
            ++start;
        line.remove_prefix(start);
        if (line.empty())
            continue;
        if (line.front() == '#')
        {
            // Our own writer records how the scan was taken (a plain comment to others).
            constexpr std::string_view tag = "# colorsurf scan_mode ";
            if (line.starts_with(tag))
            {
                try
                {
                    cloud.mode = scan_mode_from_string(trim(line.substr(tag.size())));
                }
                catch (const InvalidInput&)
                {
                    warn(diagnostics, source.string() + ":" + std::to_string(cursor.line_no()) +
                                          ": unknown scan mode " + excerpt(line) + " ignored");
                }
            }
            continue;
        }

        const char c0 = line.front();
        if (c0 == 'S' || c0 == 's')
        {
            bool well_formed = false;
            if (is_sendscan(line, well_formed))
            {
                if (!well_formed)
                    reject("expected 'Sendscan<N>' with a line number N, got " + excerpt(line));
                cloud.end_line();
                continue;
            }
        }
        if (c0 == '*' && starts_with_nocase(trim(line), "**end cloud**"))
        {
            std::size_t ignored = 0;
            std::string_view tail;
            while (cursor.next(tail))
                ignored += !trim(tail).empty();
            if (ignored > 0)
                warn(diagnostics, source.string() + ": " + std::to_string(ignored) +
                                      " non-blank line(s) after **end cloud** ignored");
            break;
        }

        double v[8];
        if (!decimal_comma && has_digit(line))
            decimal_comma = line.find(';') != std::string_view::npos;
        const NumberSplit split =
            split_numbers(line, v, kMaxColumns, decimal_comma.value_or(false));
        if (columns == 0 && !header_seen && !has_digit(line))
        {
            header_seen = true; // a CSV header row such as "x,y,z,r,g,b"
            warn(
                diagnostics,
                ParseError(source, cursor.line_no(), "skipped header row " + excerpt(line)).what());
            continue;
        }
        if (split.count != 3 && split.count != 4 && split.count != 6 && split.count != 7)
        {
            reject(split.count < 0
                       ? "expected a number, got " + excerpt(split.bad_token) + " in " +
                             excerpt(line)
                       : "expected 'x y z', 'x y z i', 'x y z r g b' or 'x y z i r g b', got " +
                             count_text(split.count) + ": " + excerpt(line));
            continue;
        }
        if (columns == 0)
        {
            columns = split.count;
            first_line = cursor.line_no();
            if (columns >= 6)
                colors.reserve(cloud.positions.capacity());
        }
        else if (split.count != columns)
        {
            reject("expected " + std::to_string(columns) + " numbers as on line " +
                   std::to_string(first_line) + ", got " + count_text(split.count) + ": " +
                   excerpt(line));
            continue;
        }
        if (!frame.fits(v[0], v[1], v[2]))
        {
            reject("expected finite coordinates (within the float range), got " + excerpt(line));
            continue;
        }
        const bool with_intensity = columns == 4 || columns == 7;
        if (with_intensity && !std::isfinite(v[3]))
        {
            reject("expected a finite intensity, got " + excerpt(line));
            continue;
        }
        if (columns >= 6)
        {
            const int c = columns - 3;
            if (!colors.add(v[c], v[c + 1], v[c + 2]))
            {
                reject("expected colors in 0..255 (or 0..1), got " + excerpt(line));
                continue;
            }
        }
        cloud.positions.push_back(frame(v[0], v[1], v[2]));
        if (with_intensity)
            cloud.intensity.push_back(static_cast<float>(v[3]));
    }
    cloud.end_line();
    colors.finish(cloud.colors);
    if (cloud.empty())
        warn(diagnostics, source.string() + ": holds no points");
    report(options.progress, "read", text.size(), text.size());
    return cloud;
}

void write_asc(const ScanCloud& cloud, AtomicWriter& out, TextLayout layout,
               const WriteOptions& options)
{
    const char sep = layout == TextLayout::Csv ? ',' : ' ';
    const bool shifted = !cloud.origin.isZero();
    if (layout == TextLayout::Csv)
    {
        std::string header = "x,y,z";
        if (cloud.has_intensity())
            header += ",intensity";
        if (cloud.has_colors())
            header += ",r,g,b";
        out.write(header + "\n");
    }
    if (layout == TextLayout::Asc && cloud.mode != ScanMode::Unknown)
        out.write("# colorsurf scan_mode " + std::string(to_string(cloud.mode)) + "\n");
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        for (std::size_t i = begin; i < end; ++i)
        {
            char* const start = out.reserve(256);
            char* p = start;
            if (shifted)
            {
                const Vec3d w = cloud.world(i);
                p = format_number(p, w.x());
                *p++ = sep;
                p = format_number(p, w.y());
                *p++ = sep;
                p = format_number(p, w.z());
            }
            else
            {
                const Vec3f& q = cloud.positions[i];
                p = format_number(p, q.x());
                *p++ = sep;
                p = format_number(p, q.y());
                *p++ = sep;
                p = format_number(p, q.z());
            }
            if (cloud.has_intensity())
            {
                *p++ = sep;
                p = format_number(p, cloud.intensity[i]);
            }
            if (cloud.has_colors())
            {
                const Rgb8 c = cloud.colors[i];
                *p++ = sep;
                p = format_number(p, unsigned{c.r});
                *p++ = sep;
                p = format_number(p, unsigned{c.g});
                *p++ = sep;
                p = format_number(p, unsigned{c.b});
            }
            *p++ = '\n';
            out.commit_bytes(static_cast<std::size_t>(p - start));
        }
        if (layout == TextLayout::Asc)
            out.write("Sendscan" + std::to_string(k + 1) + "\n");
        if (k % 256 == 0)
            report(options.progress, "write", begin, cloud.size());
    }
    if (layout == TextLayout::Asc)
        out.write("**end cloud**\n");
}

} // namespace colorsurf::io
