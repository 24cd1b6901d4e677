// SPDX-License-Identifier: MIT
// Where scan lines truly break, and the sampling scale they are judged by: scale-dependent
// decisions follow the spacing where the points are, not one global figure (issue 9).
#pragma once

#include "colorsurf/core/scan_cloud.h"

#include <cstdint>
#include <optional>
#include <vector>

namespace colorsurf
{

/// A step along a line longer than this many local spacings is a jump (a gap) unless the line
/// comes back within kBreakReturnSteps points (a spike, which despiking removes).
inline constexpr double kBreakSpacingFactor = 5.0;
inline constexpr std::size_t kBreakReturnSteps = 3;

/// A cloud of at most one line is unorganized (SPEC §0) when its storage order is no scan line:
/// the median step between consecutive points is more than this many times the median distance
/// from a point to its nearest neighbour. Along a scan line the two are alike (1 to 1.5 with
/// noise); in a cloud stored in any other order a step crosses the object.
inline constexpr double kUnorganizedStepFactor = 3.0;

/// \brief True when the cloud has no neighbour structure the line steps could walk: at most one
/// line, no sample indices, and consecutive points are not near neighbours (the median of the
/// consecutive steps of an evenly spread sample of up to ~20k points is more than
/// kUnorganizedStepFactor × median_nearest_distance). An XYZ/CSV file, an unorganized PCD or an
/// ASC without Sendscan usually is; a single profile (one line of a scan, one Sendscan) is not.
/// Fewer than 4 points are never unorganized (nothing to tell). Here rather than in ScanCloud
/// because it judges the sampling, as the rest of this file does: the line steps ask it before
/// walking a line that may not be one.
bool is_unorganized(const ScanCloud& cloud);

/// The scanner's position in the cloud's local coordinates when the cloud is in the scanner's
/// own frame: a cloud of unknown mode whose world origin lies outside its bounding box (a depth
/// camera frame, a terrestrial scan as stored). Then spacing grows with the range from it.
std::optional<Vec3d> scanner_position(const ScanCloud& cloud);

/// A typical distance as a function of the range from the scanner: quantiles of samples in bins
/// of equal count along the range, interpolated linearly between the bins' median ranges (and
/// constant beyond the first and last). With no range (no scanner), one constant. Noise and
/// spacing grow with range (noise faster: ~z² for structured light), so one ratio to the range
/// would be too tight far away and too loose near.
struct RangeProfile
{
    std::vector<float> range; ///< increasing; empty = constant `value.front()`
    std::vector<float> value; ///< same size as range, or one value; empty = 0

    double at(float r) const
    {
        if (range.empty()) // constant: the common case without a scanner, inline
            return value.empty() ? 0.0 : double(value.front());
        return interpolate(r);
    }
    double interpolate(float r) const; ///< at() when range is not empty
};

/// The profile of (range, distance) samples in up to `bins` bins (ranges ignored when
/// `by_range` is false: one bin), each bin's value its `quantile` (0.5 = the median). Takes the
/// samples by value and reorders them.
RangeProfile make_range_profile(std::vector<std::pair<float, float>> samples, bool by_range,
                                double quantile = 0.5, std::size_t bins = 16);

/// The spacing to expect between neighbouring samples of a line at a point: a profile over the
/// range from the scanner when there is one, else one median.
struct SamplingScale
{
    std::optional<Vec3f> scanner; ///< local coordinates
    RangeProfile along;           ///< median step along a line

    double at(const Vec3f& p) const
    {
        return along.at(scanner && !along.range.empty() ? (p - *scanner).norm() : 0.0f);
    }
};

/// The scale from the steps between consecutive samples (no sample gap between them) of an
/// evenly spread sample of the cloud's lines; 0 everywhere when no line has two points.
SamplingScale sampling_scale(const ScanCloud& cloud);

/// A step between neighbouring samples whose range from the scanner changes by more than
/// tan(kMaxIncidenceDeg) times its extent across the ray, beyond what noise and quantization
/// explain, is seen edge-on: no surface at up to this incidence gives it, so its samples lie on
/// two surfaces (an occluding edge; a triangle there is a "curtain"). PCL's OrganizedFastMesh
/// drops such shadowed triangles likewise.
inline constexpr double kMaxIncidenceDeg = 85.0;
/// What noise and quantization explain: this many typical depth steps (SurfaceSteps::noise), so
/// that a step of one or two disparity levels of a quantized depth frame is surface.
inline constexpr double kDepthNoiseLevels = 2.0;
/// The typical depth step is this quantile of |second difference| of the range along the lines
/// (those below a tenth of the step counted as 0), at most kDepthNoiseMaxSpacings spacings.
inline constexpr double kDepthNoiseQuantile = 0.95;
inline constexpr double kDepthNoiseMaxSpacings = 10.0;
/// A scanner sees every point within this angle of the points' mean direction from it (a
/// sensor's field of view); a guessed scanner that sees them all round is none for SurfaceSteps.
inline constexpr double kMaxViewAngleDeg = 75.0;

/// scanner_position() when it is a sensor's: every point lies within kMaxViewAngleDeg of the
/// points' mean direction from it (a guessed scanner, the world origin just outside an object's
/// box as an ASC file of a laser scan in the object's frame has it, sees them all round).
std::optional<Vec3d> sensor_position(const ScanCloud& cloud);

/// A step between samples a and b seen from the scanner: the change of range along the ray and
/// the extent across it.
struct RayStep
{
    float along;
    float across;
};

/// What one surface seen from the scanner can do between neighbouring samples (a cloud in its
/// scanner's frame, see scanner_position).
struct SurfaceSteps
{
    Vec3f scanner;       ///< local coordinates
    RangeProfile noise;  ///< the typical range step that noise and quantization make, by range
    float tan_incidence; ///< tan(kMaxIncidenceDeg)

    RayStep split(const Vec3f& a, const Vec3f& b) const
    {
        const Vec3f ra = a - scanner;
        const Vec3f rb = b - scanner;
        const float la = ra.norm();
        const float lb = rb.norm();
        const Vec3f d = b - a;
        const Vec3f mid = ra + rb;
        const float m2 = mid.squaredNorm();
        const float t = m2 > 0.0f ? d.dot(mid) : 0.0f;
        const float across2 = m2 > 0.0f ? d.squaredNorm() - t * t / m2 : d.squaredNorm();
        return {std::abs(lb - la), std::sqrt(std::max(0.0f, across2))};
    }

    /// The range change of a step of one surface seen at up to kMaxIncidenceDeg, plus the noise
    /// allowance at the step's range.
    float allowed_along(const Vec3f& a, const Vec3f& b, float across) const
    {
        const float range = 0.5f * ((a - scanner).norm() + (b - scanner).norm());
        return tan_incidence * across + float(kDepthNoiseLevels * noise.at(range));
    }

    /// True when a and b cannot be neighbouring samples of one surface: seen edge-on.
    bool edge_on(const Vec3f& a, const Vec3f& b) const
    {
        const RayStep s = split(a, b);
        return s.along > allowed_along(a, b, s.across);
    }
};

/// The surface steps of a cloud seen from its sensor (sensor_position); none otherwise. The noise
/// profile is the kDepthNoiseQuantile of |second difference| of the range along the lines, those
/// below a tenth of the step counted as 0 (a plane's range changes smoothly along a line, so what
/// is left is noise and quantization: on quantized depth, one disparity level), over an evenly
/// spread sample of the points, by range, at most kDepthNoiseMaxSpacings spacings there; 0 on a
/// clean frame, whose few edges and spikes do not reach the quantile.
std::optional<SurfaceSteps> surface_steps(const ScanCloud& cloud);

/// The line's own noise around each of its n points: the mean chord height (distance to the
/// segment of the two neighbours; 0 at the ends) of the points within half_window on either
/// side, written to out[0, n). Range noise and quantized depth show in it; a smooth curve hardly.
void local_roughness(const Vec3f* points, std::size_t n, std::size_t half_window, float* out);

/// \brief Line breaks of a raw scan: a sample_index step other than +1 (missing samples), or
/// a jump after which the line does not come back (no point within kBreakReturnSteps on either
/// side is within the step's reach of the other side, so spikes are not breaks). A jump is a
/// step longer than kBreakSpacingFactor × the local spacing (the larger of the scale at its ends
/// and the median of the 8 steps around it); in a scanner's frame (surface_steps), a step whose
/// extent across the ray is that long, or a step that long seen edge-on, while a step within
/// what a surface and the depth noise explain (one or two quantization levels of a depth frame)
/// is no jump however long. The first point of each line is 0; a cloud of one line
/// without sample indices (unorganized) has none. Parallel over lines.
[[nodiscard]] std::vector<std::uint8_t> find_line_breaks(const ScanCloud& cloud);

/// Fills cloud.line_break with find_line_breaks() when the cloud has none yet: call it before
/// removing any point, so that what a step removes is never taken for a gap later.
void ensure_line_breaks(ScanCloud& cloud);

} // namespace colorsurf
