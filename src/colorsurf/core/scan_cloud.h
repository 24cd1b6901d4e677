// SPDX-License-Identifier: MIT
// ScanCloud: a color laser scan as struct-of-arrays, organized in scan lines (SPEC §0).
#pragma once

#include "colorsurf/core/types.h"

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

namespace colorsurf
{

/// How the scan was acquired (SPEC §0, thesis 2.1).
enum class ScanMode
{
    Unknown,
    Translating, ///< object moves along Z; every point of a line shares z
    Rotating,    ///< object turns about an axis; each line is a profile; last line neighbours first
};

std::string_view to_string(ScanMode mode);
/// Parses "unknown", "translating", "rotating"; throws InvalidInput otherwise.
ScanMode scan_mode_from_string(std::string_view text);

using Mask = std::vector<std::uint8_t>; ///< one flag per point, 1 = keep (bytes, so it has data())

/// A color laser scan: points in acquisition order, grouped into scan lines.
///
/// Point i is positions[i] (+ origin) with colors[i]. Scan line k holds the points
/// [line_offsets[k], line_offsets[k + 1]). An unorganized cloud is one line.
/// Optional channels are empty or hold one value per point; validate() checks this.
/// Coordinates are stored relative to `origin` so float32 keeps sub-millimetre precision
/// for survey coordinates (readers choose the origin, writers add it back in double).
struct ScanCloud
{
    std::vector<Vec3f> positions;
    std::vector<Rgb8> colors;                ///< empty = no color
    std::vector<Vec3f> normals;              ///< optional, unit length
    std::vector<float> intensity;            ///< optional, as the scanner reported it
    std::vector<std::uint32_t> sample_index; ///< optional: index of the point's sample on its
                                             ///< line in the scanner's grid (PTX row, PCD
                                             ///< column), so missing samples leave visible gaps
    std::vector<std::uint8_t> line_break;    ///< optional: 1 = the line truly breaks just before
                                             ///< this point (missing samples, no return, a jump):
                                             ///< meshing never bridges it, and bridges every other
                                             ///< step however long (a simplified run is not a gap).
                                             ///< Found on the raw scan (scan::mark_line_breaks),
                                             ///< then carried: removing a point moves its break to
                                             ///< the next point kept on its line
    std::vector<std::uint32_t> line_offsets{0}; ///< line_count() + 1 entries, first 0, last size()
    ScanMode mode = ScanMode::Unknown;
    Vec3d origin = Vec3d::Zero(); ///< global shift: world position = origin + positions[i]

    std::size_t size() const { return positions.size(); }
    bool empty() const { return positions.empty(); }
    std::size_t line_count() const { return line_offsets.size() - 1; }
    std::pair<std::size_t, std::size_t> line_range(std::size_t k) const
    {
        return {line_offsets[k], line_offsets[k + 1]};
    }
    std::size_t line_size(std::size_t k) const { return line_offsets[k + 1] - line_offsets[k]; }
    bool has_colors() const { return !colors.empty(); }
    bool has_normals() const { return !normals.empty(); }
    bool has_intensity() const { return !intensity.empty(); }
    bool has_sample_index() const { return !sample_index.empty(); }
    bool has_line_breaks() const { return !line_break.empty(); }
    Vec3d world(std::size_t i) const { return origin + positions[i].cast<double>(); }

    /// Ends the current scan line at the current point count; an empty line is not recorded.
    void end_line()
    {
        if (line_offsets.back() != positions.size())
            line_offsets.push_back(static_cast<std::uint32_t>(positions.size()));
    }
};

/// Checks the invariants documented on ScanCloud.
/// \throws InvalidInput naming the first broken invariant.
void validate(const ScanCloud& cloud);

/// Counts of what select_points() removed.
struct SelectStats
{
    std::size_t removed_points = 0;
    std::size_t removed_lines = 0; ///< lines left empty, which vanish
};

/// Keeps the points whose mask flag is non-zero, with every channel and the line structure kept
/// in step; lines left empty vanish; a removed point's line break moves to the next point kept
/// on its line. mask.size() must equal cloud.size().
/// \throws InvalidInput on a mask of the wrong size.
[[nodiscard]] ScanCloud select_points(const ScanCloud& cloud, const Mask& mask,
                                      SelectStats* stats = nullptr);

/// 1 where `mask` is 0 and 0 where it is not: a selection turned into a keep-mask.
[[nodiscard]] Mask inverted(const Mask& mask);

/// Bounding box of the world positions (origin added).
BBox bounding_box(const ScanCloud& cloud);

} // namespace colorsurf
