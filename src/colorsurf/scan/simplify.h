// SPDX-License-Identifier: MIT
// The five scan-line simplifiers of the thesis (SPEC §5, thesis 3.3), each keeping color
// boundaries (3.4), and a voxel-grid downsample for unorganized clouds.
#pragma once

#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/scan/color_boundary.h"

#include <cstdint>

namespace colorsurf::scan
{

// Scale-dependent parameters are in scan units; 0 means "derived from the data's median point
// spacing s" (median_spacing) with the factor given on the field, so defaults work on
// scans in any unit (where the spacing is 0 they become 0, which keeps about every point).
// Every simplifier keeps the first and last point of each line and every color-boundary point
// (color.enabled and the cloud has colors; color_boundaries() decides). All run in O(n) or
// O(n log n), lines in parallel, with the same result for any thread count. Each validates its
// params and the cloud (validate()) on entry and throws InvalidInput naming `Struct.field` and
// the value. Each takes an optional Progress (null = none), reports to it per block of lines,
// and throws Cancelled from the calling thread once it is cancelled.

/// Factors of the median spacing s that the scale parameters default to (0 = derived).
inline constexpr double kSpatialSpacingFactor = 3.0;
inline constexpr double kHeightSpacingFactor = 3.0;
inline constexpr double kChordSpacingFactor = 0.5;
/// The derived chord tolerance is also at least this many times the line's own noise there
/// (core local_roughness over kChordNoiseWindow points on either side): keeping the noise is
/// no fidelity.
inline constexpr double kChordNoiseFactor = 2.5;
inline constexpr std::size_t kChordNoiseWindow = 8;
inline constexpr double kGridSpacingFactor = 4.0;
inline constexpr double kVoxelSpacingFactor = 3.0;

/// A scale parameter as the simplifiers use it: `value` when > 0, else factor × median spacing.
double resolve_scale(double value, double factor, const ScanCloud& cloud);

struct FactorParams
{
    std::uint32_t n = 2; ///< keep every n-th point, >= 2
    ColorBoundaryParams color;
};

/// \brief Keeps every n-th point of each line (SPEC §5, thesis 3.3.1): points b, b + n, ...
/// of a line starting at b, its last point and the color-boundary points.
[[nodiscard]] Keep simplify_factor(const ScanCloud& cloud, const FactorParams& params = {},
                                   const Progress* progress = nullptr);

struct SpatialParams
{
    double distance = 0.0; ///< d, finite, >= 0; 0 = 3 s
    ColorBoundaryParams color;
};

/// \brief Keeps a point when its distance to the last kept point is >= d (SPEC §5, thesis 3.3.2).
/// Forced points (color boundaries, the line's last point) are kept whatever their distance and
/// become the last kept point.
/// \post Consecutive kept points are at least d apart unless the second is forced; every removed
/// point lies closer than d to the kept point before it.
[[nodiscard]] Keep simplify_spatial(const ScanCloud& cloud, const SpatialParams& params = {},
                                    const Progress* progress = nullptr);

/// The finest step a simplifier takes: a millionth of the scan's bounding-box diagonal (float
/// coordinates resolve about 6e-8 of it); 0 for a scan of one point.
double finest_step(const ScanCloud& cloud);

struct HeightParams
{
    double step = 0.0; ///< T along the line's chord direction, finite, >= 0; 0 = 3 s
    ColorBoundaryParams color;
};

struct HeightResult
{
    ScanCloud cloud; ///< the kept points plus the inserted ones, in line order
    Mask synthetic;  ///< 1 = a point inserted by interpolation (3.5), color interpolated too
};

/// \brief Height decision (SPEC §5, thesis 3.3.3).
/// \details A line's chord direction runs from its first to its last point (to the point
/// farthest from the first if those coincide); a point's x is its projection on it. From the
/// current point (x_n) the next kept point is the one nearest to x_n + T among the following
/// points up to x_n + 2T, never passing a color-boundary point or the line's end. When no point
/// lies within 2T, a point is inserted at x_n + T on the segment to the next real point: every
/// channel interpolated linearly (position, color rounded, intensity, normal renormalized;
/// sample_index of the nearer end), marked in `synthetic`, as long as the line has passed over
/// more real points than it has inserted (so no line grows: a step finer than the spacing makes
/// no points) and the insertion moves on (else the next real point is kept). The thesis' eq. 3.5
/// inserts the midpoint and keeps y; stepping by T keeps the spacing even across wide gaps. Meant
/// for translating scans, where x is the scan direction; it runs on any lines, looking at most 64 +
/// 16 ⌈T / s⌉ points ahead per step (never the limit on a scan line; it keeps an unorganized cloud
/// from taking quadratic time). Lines, mode and origin are kept; real points are copied with all
/// their channels.
[[nodiscard]] HeightResult simplify_height(const ScanCloud& cloud, const HeightParams& params = {},
                                           const Progress* progress = nullptr);

struct ChordParams
{
    double tolerance = 0.0; ///< S, finite, >= 0; 0 = derived where the points are, per anchor
                            ///< (local_chord_tolerance; 0.5 s for a cloud of one line)
    ColorBoundaryParams color;
};

/// \brief Chord simplification (SPEC §5, thesis 3.3.4): from an anchor P_a, extend the chord
/// P_a P_k while every point between lies within S of the segment; when one does not, P_{k-1}
/// is kept and becomes the next anchor. A forced point (color boundary, line end) ends the
/// chord there. Exactly this greedy rule, with an O(1) bound that saves rechecking the points
/// between at most extensions (about 3 point tests per point on scans at the default S).
/// \post Every removed point lies within S of the segment of the two kept points around it,
/// so within S of its line's polyline of kept points (S shaved by 1e-9 relative, so this holds
/// however the caller rounds).
/// The chord tolerance simplify_chord() derives at each point when ChordParams::tolerance is 0:
/// the larger of kChordSpacingFactor × the local sampling spacing (core sampling_scale: grows
/// with range in a scanner's frame) and kChordNoiseFactor × the line's own noise there, so far,
/// noisy points of a depth frame simplify as well as near ones. A chord takes its anchor's S.
[[nodiscard]] std::vector<float> local_chord_tolerance(const ScanCloud& cloud);

[[nodiscard]] Keep simplify_chord(const ScanCloud& cloud, const ChordParams& params = {},
                                  const Progress* progress = nullptr);

struct GridParams
{
    double cell = 0.0;      ///< T, the longest cell along the line (arc length), finite,
                            ///< >= 0; 0 = 4 s
    bool color_mode = true; ///< 3.4.2: no color averaging: keep real points only
    ColorBoundaryParams color;
};

/// \brief Grid simplification (SPEC §5, thesis 3.3.5 and 3.4.2, K.H. Lee).
/// \details Each line is cut at its forced points (line ends, color boundaries); each piece is
/// split recursively at the interior point of largest curvature angle (SPEC §3) among those in
/// the middle half of the cell by arc length (and, when the cell is at most 2T long, leaving
/// both halves no longer than T), until no cell is longer than T (arc length) or has no interior
/// point. The margin keeps a line of steadily growing curvature from being split next to its
/// end again and again, which would keep every point. Color mode keeps the cell bounds (the
/// largest-curvature points) and the forced points: real points, all channels untouched.
/// Plain mode keeps the forced points and replaces each run of points from one split point to
/// the next by its mean (a new point: position, color, intensity averaged, normal averaged and
/// renormalized, sample_index of the member nearest the mean); with color.enabled = false that
/// is the thesis' grid, which blurs color boundaries.
/// \post Color mode: consecutive kept points are at most T apart along the line (or were
/// neighbours). Lines, mode and origin are kept.
[[nodiscard]] ScanCloud simplify_grid(const ScanCloud& cloud, const GridParams& params = {},
                                      const Progress* progress = nullptr);

struct VoxelParams
{
    double voxel = 0.0; ///< edge of a cubic voxel, finite, >= 0; 0 = 3 s
};

/// \brief Voxel-grid downsample for unorganized clouds: keeps, per occupied voxel, the actual
/// input point nearest the centroid of the voxel's points (its color untouched, ties to the
/// lower index), not an average. Voxels are aligned to the minimum corner of the stored
/// positions' bounding box; lines are ignored. O(n) with a hash table; deterministic.
/// \throws InvalidInput also when the cloud spans more than 2^31 voxels along an axis.
[[nodiscard]] Keep downsample_voxel(const ScanCloud& cloud, const VoxelParams& params = {},
                                    const Progress* progress = nullptr);

} // namespace colorsurf::scan
