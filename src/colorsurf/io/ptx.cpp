// SPDX-License-Identifier: MIT
// PTX (Leica Cyclone export) reader and writer (SPEC §1).
#include "colorsurf/io/ptx.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/cloud_builder.h"
#include "colorsurf/io/text.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace colorsurf::io
{

namespace
{

constexpr std::size_t kProgressBytes = std::size_t{1} << 20;
constexpr std::size_t kProgressPoints = std::size_t{1} << 16;
/// The shortest PTX point line ("0 0 0 0\n"); bounds how many points the remaining bytes can hold,
/// so a header that claims billions of points cannot make us reserve gigabytes.
constexpr std::size_t kMinPointLineBytes = 8;
/// Intensity written for points of a cloud that has none: mid-scale of the 0..1 range Cyclone
/// uses, since 0 reads as "no return" in some viewers.
constexpr float kDefaultIntensity = 0.5f;

bool next_nonblank(LineCursor& cursor, std::string_view& line)
{
    while (cursor.next(line))
        if (!trim(line).empty())
            return true;
    return false;
}

bool all_finite(const double* v, int n)
{
    for (int k = 0; k < n; ++k)
        if (!std::isfinite(v[k]))
            return false;
    return true;
}

/// Reads the PTX header of one scan and its points into a ScanCloud.
class PtxReader
{
public:
    PtxReader(std::string_view text, const std::filesystem::path& source,
              const ReadOptions& options, Diagnostics* diagnostics)
        : text_(text)
        , source_(source)
        , options_(options)
        , diagnostics_(diagnostics)
        , cursor_(text)
        , frame_(cloud_, options.shift_large_coordinates)
    {
        cloud_.mode = ScanMode::Unknown;
    }

    ScanCloud run()
    {
        std::string_view line;
        std::size_t scans = 0;
        while (next_nonblank(cursor_, line))
        {
            ++scans;
            read_scan(scans, line);
        }
        if (scans == 0)
            warn(diagnostics_, source_.string() + ": empty PTX file, no scans");
        report(options_.progress, "read ptx", text_.size(), text_.size());
        return std::move(cloud_);
    }

private:
    [[noreturn]] void fail(std::size_t line_no, const std::string& message) const
    {
        throw ParseError(source_, line_no, message);
    }

    /// Parses `line` as exactly n finite numbers, else a fatal header error.
    void header_numbers(std::string_view line, double* out, int n, const std::string& what) const
    {
        const NumberSplit s = split_numbers(line, out, n);
        if (s.count != n || !all_finite(out, n))
            fail(cursor_.line_no(), "expected " + what + ", got " + excerpt(line));
    }

    std::string_view next_header_numbers(double* out, int n, const std::string& what)
    {
        std::string_view line;
        if (!next_nonblank(cursor_, line))
            fail(cursor_.line_no() + 1, "expected " + what + ", got the end of the file");
        header_numbers(line, out, n, what);
        return line;
    }

    std::uint32_t header_count(std::string_view line, const std::string& what) const
    {
        double v = 0;
        header_numbers(line, &v, 1, what);
        if (v < 0 || v != std::floor(v) || v > std::numeric_limits<std::uint32_t>::max())
            fail(cursor_.line_no(), "expected " + what + ", got " + excerpt(line));
        return static_cast<std::uint32_t>(v);
    }

    /// A bad point line: fatal, or skipped and counted when lenient. The sample stays a gap, so
    /// the rows of the following points keep their place in the grid.
    void bad_point(std::string_view line, const std::string& expected)
    {
        const std::string message = "expected " + expected + ", got " + excerpt(line);
        if (!options_.lenient)
            fail(cursor_.line_no(), message);
        if (diagnostics_)
            diagnostics_->skip(ParseError(source_, cursor_.line_no(), message).what());
    }

    void read_scan(std::size_t scan_no, std::string_view first_line)
    {
        const std::string scan = "scan " + std::to_string(scan_no);
        const std::size_t header_line = cursor_.line_no();
        const std::uint32_t columns =
            header_count(first_line, "the column count of " + scan + " (one whole number)");
        std::string_view line;
        if (!next_nonblank(cursor_, line))
            fail(cursor_.line_no() + 1,
                 "expected the row count of " + scan + ", got the end of the file");
        const std::uint32_t rows =
            header_count(line, "the row count of " + scan + " (one whole number)");

        double v[7];
        next_header_numbers(v, 3, "the scanner position of " + scan + " (3 numbers)");
        for (int k = 0; k < 3; ++k)
            next_header_numbers(
                v, 3, "scanner axis " + std::to_string(k + 1) + " of " + scan + " (3 numbers)");

        // Row-vector convention: world = [x y z 1] · M, so the translation is the 4th row and the
        // 4th column must be 0 0 0 1. A file with the translation in the 4th column was written
        // with the other convention; applying it would silently misplace the whole scan.
        double m[4][4];
        for (int r = 0; r < 4; ++r)
        {
            const std::string what =
                "transform row " + std::to_string(r + 1) + " of " + scan + " (4 numbers)";
            const std::string_view row_line = next_header_numbers(m[r], 4, what);
            const double expected = r == 3 ? 1.0 : 0.0;
            if (std::fabs(m[r][3] - expected) > 1e-9)
                fail(cursor_.line_no(), "expected " + what + " ending in " + (r == 3 ? "1" : "0") +
                                            " (PTX transforms are row-vector style, translation in "
                                            "row 4), got " +
                                            excerpt(row_line));
        }
        const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        if (!(std::fabs(det) > 1e-30))
            fail(cursor_.line_no(), "the transform of " + scan +
                                        " is singular (its 3x3 part has determinant " +
                                        readable_number(det) +
                                        "): every point would collapse onto a plane or a point");
        bool identity = true;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                identity = identity && m[r][c] == (r == c ? 1.0 : 0.0);

        const std::uint64_t expected_points = std::uint64_t{columns} * rows;
        const std::size_t room = cursor_.rest().size() / kMinPointLineBytes + 1;
        const std::size_t reserve = static_cast<std::size_t>(
            std::min<std::uint64_t>(expected_points, static_cast<std::uint64_t>(room)));
        cloud_.positions.reserve(cloud_.positions.size() + reserve);
        cloud_.intensity.reserve(cloud_.intensity.size() + reserve);
        cloud_.sample_index.reserve(cloud_.sample_index.size() + reserve);

        int scan_values = 0; // 4 or 7 once a point of this scan decided it
        std::uint64_t done = 0;
        // Zero rows: no points and no lines, however many columns are claimed (and no loop over
        // four billion empty columns).
        for (std::uint32_t c = 0; rows > 0 && c < columns; ++c)
        {
            for (std::uint32_t r = 0; r < rows; ++r, ++done)
            {
                if (!cursor_.next(line))
                {
                    const std::string message =
                        scan + " (header at line " + std::to_string(header_line) +
                        ") is truncated: expected " + std::to_string(expected_points) +
                        " points (" + std::to_string(columns) + " columns x " +
                        std::to_string(rows) + " rows), got " + std::to_string(done);
                    if (!options_.lenient)
                        fail(cursor_.line_no() + 1, message);
                    // Lenient: the complete columns and the part of this one are kept.
                    if (diagnostics_)
                        diagnostics_->skip(ParseError(source_, cursor_.line_no() + 1,
                                                      message + "; the points before it are kept")
                                               .what());
                    cloud_.end_line();
                    return;
                }
                if (cursor_.offset() >= next_report_)
                {
                    report(options_.progress, "read ptx", cursor_.offset(), text_.size());
                    next_report_ = cursor_.offset() + kProgressBytes;
                }
                const NumberSplit s = split_numbers(line, v, 7);
                const bool shape_ok = s.count == 4 || s.count == 7;
                // Missing samples are "0 0 0 0" even in colored scans of some exporters, so they
                // are recognised before the column count is checked and never decide it.
                if (shape_ok && v[0] == 0 && v[1] == 0 && v[2] == 0)
                    continue;
                if (!shape_ok)
                {
                    bad_point(line, scan_values == 7   ? "'x y z i r g b'"
                                    : scan_values == 4 ? "'x y z i'"
                                                       : "'x y z i' or 'x y z i r g b'");
                    continue;
                }
                if (scan_values == 0)
                {
                    decide_colors(scan, s.count, line);
                    scan_values = s.count;
                }
                if (s.count != scan_values)
                {
                    bad_point(line, scan_values == 7 ? "'x y z i r g b' like the rest of " + scan
                                                     : "'x y z i' like the rest of " + scan);
                    continue;
                }
                if (!all_finite(v, s.count) || !std::isfinite(static_cast<float>(v[3])))
                {
                    bad_point(line, "finite numbers");
                    continue;
                }
                if (s.count == 7 && !(v[4] >= 0 && v[4] <= 255 && v[5] >= 0 && v[5] <= 255 &&
                                      v[6] >= 0 && v[6] <= 255))
                {
                    bad_point(line, "colors 0..255");
                    continue;
                }
                double x = v[0], y = v[1], z = v[2];
                if (!identity)
                {
                    x = v[0] * m[0][0] + v[1] * m[1][0] + v[2] * m[2][0] + m[3][0];
                    y = v[0] * m[0][1] + v[1] * m[1][1] + v[2] * m[2][1] + m[3][1];
                    z = v[0] * m[0][2] + v[1] * m[1][2] + v[2] * m[2][2] + m[3][2];
                }
                const Vec3f p = frame_(x, y, z);
                if (!p.allFinite())
                {
                    bad_point(line, "coordinates within the float range");
                    continue;
                }
                cloud_.positions.push_back(p);
                cloud_.intensity.push_back(static_cast<float>(v[3]));
                cloud_.sample_index.push_back(r);
                if (s.count == 7)
                    cloud_.colors.push_back({static_cast<std::uint8_t>(std::lround(v[4])),
                                             static_cast<std::uint8_t>(std::lround(v[5])),
                                             static_cast<std::uint8_t>(std::lround(v[6]))});
            }
            if (cloud_.positions.size() > std::numeric_limits<std::uint32_t>::max())
                fail(cursor_.line_no(), "more than 4294967295 points, the most a ScanCloud holds");
            cloud_.end_line();
        }
    }

    /// The first real point of a scan decides whether it is colored; all scans must agree, since a
    /// ScanCloud has colors for every point or for none.
    void decide_colors(const std::string& scan, int values, std::string_view line)
    {
        if (file_values_ != 0 && values != file_values_)
            fail(cursor_.line_no(),
                 "expected " + std::string(file_values_ == 7 ? "'x y z i r g b'" : "'x y z i'") +
                     " points like the scans before " + scan +
                     " (all scans must agree on colors), got " + excerpt(line));
        file_values_ = values;
        if (values == 7)
            cloud_.colors.reserve(cloud_.positions.capacity());
    }

    std::string_view text_;
    const std::filesystem::path& source_;
    const ReadOptions& options_;
    Diagnostics* diagnostics_;
    LineCursor cursor_;
    ScanCloud cloud_;
    LocalFrame frame_;
    int file_values_ = 0; // 4 or 7 once the first scan decided
    std::size_t next_report_ = kProgressBytes;
};

/// Appends one coordinate. With no global shift the float is printed shortest (what the user
/// sees is what they stored), checked to read back exactly through double as the reader parses
/// it: two floats of 2^32 do not (7.038531e-26 reads as a double that rounds to the next float).
/// Otherwise the shortest text of the double world coordinate, which is exact by construction.
char* put_coordinate(char* p, float local, double world, bool shifted)
{
    if (!shifted)
    {
        char* end = format_number(p, local);
        double back = 0;
        std::from_chars(p, end, back);
        if (static_cast<float>(back) == local)
            return end;
    }
    return format_number(p, world);
}

} // namespace

ScanCloud read_ptx(std::string_view text, const std::filesystem::path& source,
                   const ReadOptions& options, Diagnostics* diagnostics)
{
    return PtxReader(text, source, options, diagnostics).run();
}

void write_ptx(const ScanCloud& cloud, AtomicWriter& out, const WriteOptions& options)
{
    validate(cloud);
    // Check everything before the first byte goes out.
    const std::uint64_t rows = grid_width(cloud, "PTX rows");
    for (std::size_t i = 0; i < cloud.intensity.size(); ++i)
        if (!std::isfinite(cloud.intensity[i]))
            throw InvalidInput("ScanCloud.intensity[" + std::to_string(i) +
                               "] is not finite; PTX cannot store it");

    const bool colored = cloud.has_colors();
    const bool shifted = cloud.origin != Vec3d::Zero();
    char header[256];
    char* h = header;
    h = format_number(h, static_cast<std::uint64_t>(cloud.line_count()));
    *h++ = '\n';
    h = format_number(h, rows);
    static constexpr std::string_view kFixed = "\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                                               "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
    h = std::copy(kFixed.begin(), kFixed.end(), h);
    out.write(header, static_cast<std::size_t>(h - header));

    const std::string_view missing = colored ? "0 0 0 0 0 0 0\n" : "0 0 0 0\n";
    constexpr std::size_t kMaxRecord = 4 * 32 + 3 * 4 + 8;
    std::size_t since_report = 0;
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        std::uint64_t row = 0;
        for (std::size_t i = begin; i < end; ++i)
        {
            const std::uint64_t target =
                cloud.has_sample_index() ? cloud.sample_index[i] : i - begin;
            for (; row < target; ++row)
                out.write(missing);
            ++row;
            char* const start = out.reserve(kMaxRecord);
            char* p = start;
            const Vec3f& local = cloud.positions[i];
            const Vec3d world = cloud.world(i);
            // (0, 0, 0) means "no sample" in PTX; a real point there gets x = 1e-300, which
            // reads back as 0 in float, so the point survives a round trip.
            if (world == Vec3d::Zero())
                p = format_number(p, 1e-300);
            else
                p = put_coordinate(p, local.x(), world.x(), shifted);
            *p++ = ' ';
            p = put_coordinate(p, local.y(), world.y(), shifted);
            *p++ = ' ';
            p = put_coordinate(p, local.z(), world.z(), shifted);
            *p++ = ' ';
            p = format_number(p, cloud.has_intensity() ? cloud.intensity[i] : kDefaultIntensity);
            if (colored)
            {
                const Rgb8 c = cloud.colors[i];
                for (unsigned value : {unsigned{c.r}, unsigned{c.g}, unsigned{c.b}})
                {
                    *p++ = ' ';
                    p = format_number(p, value);
                }
            }
            *p++ = '\n';
            out.commit_bytes(static_cast<std::size_t>(p - start));
            if (++since_report == kProgressPoints)
            {
                since_report = 0;
                report(options.progress, "write ptx", i + 1, cloud.size());
            }
        }
        for (; row < rows; ++row)
            out.write(missing);
    }
    report(options.progress, "write ptx", cloud.size(), cloud.size());
}

} // namespace colorsurf::io
