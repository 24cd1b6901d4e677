// SPDX-License-Identifier: MIT
// ScanCloud: a color laser scan as struct-of-arrays, organized in scan lines (SPEC §0).
#pragma once

#include "colorsurf/core/channels.h"
#include "colorsurf/core/types.h"

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace colorsurf
{

/// The bits of the per-point flags (ScanCloud::flags, TriMesh::flags).
namespace vertex_flag
{
/// On a color boundary of the scan it came from (SPEC §5): the mesh step sets it, decimation
/// avoids moving it off the boundary.
inline constexpr std::uint8_t color_boundary = 1;
} // namespace vertex_flag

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

/// One byte flag per point, of the meaning its user documents (1 = color boundary, 1 = spike,
/// 1 = on the platform). Bytes, so it has data().
using Mask = std::vector<std::uint8_t>;

/// Per-point flags of one fixed meaning, a distinct type per meaning (DESIGN.md: Keep and
/// Selection), so that a selection cannot be passed where a keep-mask is expected: made only
/// explicitly, from a size and a value or from the flags.
template <class Meaning>
class PointFlags
{
public:
    using value_type = std::uint8_t;
    using iterator = Mask::iterator;
    using const_iterator = Mask::const_iterator;

    PointFlags() = default;
    PointFlags(std::size_t size, std::uint8_t value)
        : flags_(size, value)
    {
    }
    explicit PointFlags(Mask flags)
        : flags_(std::move(flags))
    {
    }

    std::size_t size() const { return flags_.size(); }
    bool empty() const { return flags_.empty(); }
    std::uint8_t& operator[](std::size_t i) { return flags_[i]; }
    std::uint8_t operator[](std::size_t i) const { return flags_[i]; }
    std::uint8_t* data() { return flags_.data(); }
    const std::uint8_t* data() const { return flags_.data(); }
    auto begin() { return flags_.begin(); }
    auto end() { return flags_.end(); }
    auto begin() const { return flags_.begin(); }
    auto end() const { return flags_.end(); }
    const Mask& flags() const { return flags_; }
    /// Points whose flag is set.
    std::size_t count() const
    {
        std::size_t n = 0;
        for (const std::uint8_t f : flags_)
            n += f != 0;
        return n;
    }
    bool operator==(const PointFlags&) const = default;

private:
    Mask flags_;
};

struct KeepMeaning;
struct SelectionMeaning;
/// 1 = keep the point: what the simplifiers, despike and outlier removal return and
/// select_points() takes.
using Keep = PointFlags<KeepMeaning>;
/// 1 = the point is selected (for deletion, unless the caller keeps the inside): what the
/// select_* functions return.
using Selection = PointFlags<SelectionMeaning>;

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
    std::vector<std::uint8_t> flags;         ///< optional bits per point (vertex_flag): what a step
                                     ///< marked for a later one (the mesh step's color-boundary
                                     ///< points, for decimation)
    std::vector<double> gps_time;  ///< optional: the time each point was taken, in seconds (LAS
                                   ///< GPS time: double, as a float would round survey times of
                                   ///< ~1e9 s to a minute)
    std::vector<float> scan_angle; ///< optional: the scanner's angle to nadir, degrees (LAS)
    std::vector<std::uint8_t> classification;   ///< optional: the ASPRS class (LAS: 2 = ground)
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

/// The per-point channels of clouds c, more... (core/channels.h), the one list of them.
template <class F, class C, class... More>
requires std::same_as<std::remove_const_t<C>, ScanCloud>
void visit_channels(F&& f, C& c, More&... more)
{
    f(channel::position, c.positions, more.positions...);
    f(channel::color, c.colors, more.colors...);
    f(channel::normal, c.normals, more.normals...);
    f(channel::intensity, c.intensity, more.intensity...);
    f(channel::sample_index, c.sample_index, more.sample_index...);
    f(channel::line_break, c.line_break, more.line_break...);
    f(channel::flags, c.flags, more.flags...);
    f(channel::gps_time, c.gps_time, more.gps_time...);
    f(channel::scan_angle, c.scan_angle, more.scan_angle...);
    f(channel::classification, c.classification, more.classification...);
}

/// The most points a ScanCloud holds: its line offsets and sample indices are 32-bit.
inline constexpr std::uint64_t kMaxCloudPoints = 0xFFFFFFFFu;

/// Throws InvalidParameter "WHAT = N exceeds the ... points a ScanCloud can index" when
/// `points` is more than kMaxCloudPoints (`what` names what makes them: "SynthParams.lines *
/// SynthParams.points_per_line").
void require_indexable(std::uint64_t points, std::string_view what);

/// The width of the scanner's grid the lines sit in: the longest line, or the largest sample
/// index + 1 (a writer of an organized format places point i at its sample index).
/// \throws InvalidInput naming `written_as` ("PTX rows") when the sample indices do not
/// increase along a line, so two points would share a cell.
std::uint64_t grid_width(const ScanCloud& cloud, std::string_view written_as);

/// Checks the invariants documented on ScanCloud.
/// \throws InvalidInput naming the first broken invariant.
void validate(const ScanCloud& cloud);

/// Counts of what select_points() removed.
struct SelectStats
{
    std::size_t removed_points = 0;
    std::size_t removed_lines = 0;    ///< lines left empty, which vanish
    std::vector<std::uint32_t> birth; ///< the input index of each output point, so that a
                                      ///< channel the cloud does not hold can follow
};

/// Keeps the points whose flag is set, with every channel and the line structure kept in step;
/// lines left empty vanish; a removed point's line break moves to the next point kept on its
/// line. keep.size() must equal cloud.size().
/// \throws InvalidInput on a mask of the wrong size.
[[nodiscard]] ScanCloud select_points(const ScanCloud& cloud, const Keep& keep,
                                      SelectStats* stats = nullptr);

/// The points not selected: what deleting the selection keeps.
[[nodiscard]] Keep outside(const Selection& selection);
/// The selected points: what keeping the selection (deleting the rest) keeps.
[[nodiscard]] Keep inside(const Selection& selection);

/// Bounding box of the world positions (origin added).
BBox bounding_box(const ScanCloud& cloud);

} // namespace colorsurf
