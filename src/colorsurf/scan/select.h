// SPDX-License-Identifier: MIT
// Redundant-data deletion (SPEC §2, thesis 3.1): selection through the camera, by scan line and
// by spatial partition. Every function returns a selection mask (1 = selected); delete with
// select_points(cloud, outside(selection)).
#pragma once

#include "colorsurf/core/camera.h"
#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"

#include <cstdint>
#include <span>
#include <vector>

namespace colorsurf::scan
{

/// True when every turn of the closed polygon has the same sign (thesis 3.1, SPEC §2; collinear
/// vertices allowed, repeated vertices ignored) and the outline winds once: the thesis' sign
/// test alone would also call a pentagram convex. Fewer than 3 distinct vertices, no area, an
/// outline that doubles back or a non-finite vertex is not convex.
bool is_convex(std::span<const Vec2d> polygon);
/// Cross-product sign test (thesis 3.1, eq. 3.3): p is inside or on a convex polygon of either
/// orientation. A point exactly on an edge (E × V exactly 0) counts as inside.
/// \pre is_convex(polygon); otherwise the answer means nothing. False for fewer than 3 vertices
/// or a non-finite p.
bool inside_convex(std::span<const Vec2d> polygon, const Vec2d& p);
/// Non-zero winding rule (SPEC §2): works for concave (lasso) and self-intersecting polygons
/// (a region wound twice, like a pentagram's centre, is inside). A point exactly on an edge (the
/// same E × V as inside_convex() exactly 0, within the edge's extent) counts as inside, so on a
/// convex polygon both tests agree. False for fewer than 3 vertices or a non-finite p.
bool inside_polygon(std::span<const Vec2d> polygon, const Vec2d& p);

struct PolygonSelectParams
{
    bool visible_only = false;    ///< only points not occluded in the view (depth test, 5.2.3)
    int point_size = 3;           ///< pixels each point covers in the depth buffer, 1..64
    double depth_tolerance = 0.0; ///< eye-space distance a point may lie behind another
                                  ///< point's square and still count as visible, >= 0, taken
                                  ///< as is; 0 = 2 s plus that square's own depth slope times
                                  ///< the two points' screen distance (so that no surface hides
                                  ///< behind its own points, however steeply it is seen)
};

/// \brief Points whose window position (Camera::project) lies inside a polygon given in mouse
/// pixels (origin top-left, as DESIGN.md's CLI takes it). Convex polygons take the cross-product
/// test, others the winding rule; both give the same answer on convex polygons. Points behind the
/// eye (clip w <= 0) are never selected.
/// \details visible_only (thesis 5.2.3) draws the cloud itself, each point a point_size square
/// (core/depth_buffer.h, VisibilityBuffer), and keeps the points that no other point's square
/// covers from further in front than the tolerance: every point of a surface facing the eye up
/// to near its silhouette, and none that another part of the surface (or another surface, down
/// to a gap of a few point spacings) covers; points outside the viewport or outside the near/far
/// planes are not visible. No GL context is needed; the result is the same for any thread count.
/// Reports to `progress` per block of points.
/// \throws InvalidInput for fewer than 3 vertices or a non-finite one, invalid params, a camera
/// with non-finite matrices or an empty viewport (or, with visible_only, one over 8192 x 8192
/// pixels), or a cloud that fails validate(); Cancelled once `progress` is cancelled.
[[nodiscard]] Selection select_in_polygon(const ScanCloud& cloud, const Camera& camera,
                                          std::span<const Vec2d> polygon_pixels,
                                          const PolygonSelectParams& params = {},
                                          const Progress* progress = nullptr);

/// Every point of the listed scan lines (SPEC §2, thesis 6.2); repeated indices are harmless.
/// \throws InvalidInput naming the first index out of range and the line count.
[[nodiscard]] Selection select_lines(const ScanCloud& cloud, std::span<const std::uint32_t> lines);

struct BrokenLineParams
{
    std::uint32_t min_points = 5; ///< a line with fewer points is broken
    double min_length = 0.0;      ///< a line shorter than this (polyline length) is broken; 0 = off
    double min_share = 0.05;      ///< relative to the scan's typical line, in [0, 1): a line with
                                  ///< fewer points than this share of the median line's, or shorter
                                  ///< than this share of the median line length, is broken; 0 = off
};

/// The fields of BrokenLineParams (core/params.h).
template <class V>
void visit_params(BrokenLineParams& p, V&& v)
{
    v(p.min_points, {.key = "min_points",
                     .help = "A line with fewer points is broken",
                     .unit = Unit::Count,
                     .soft_max = 100});
    v(p.min_length, {.key = "min_length",
                     .help = "A line shorter than this (polyline length) is broken (0: off)",
                     .min = 0.0,
                     .unit = Unit::Length,
                     .soft_max = 100});
    v(p.min_share, {.key = "min_share",
                    .help = "A line with fewer points or a shorter polyline than this share of "
                            "the median line's is broken (0: off)",
                    .min = 0.0,
                    .max = 1.0,
                    .unit = Unit::Fraction});
}

/// \brief Every point of the "broken" lines (SPEC §2, thesis 6.2, Fig 6.6b): fewer than
/// min_points points, (when min_length > 0) a polyline shorter than min_length, or (when
/// min_share > 0) fewer points or a shorter polyline than min_share of the median line's: stray
/// lines are judged against the scan's own lines, whatever its size and unit. A cloud of one
/// line is judged by min_points and min_length alone.
/// \throws InvalidInput for a negative or non-finite min_length, or min_share outside [0, 1).
[[nodiscard]] Selection select_broken_lines(const ScanCloud& cloud,
                                            const BrokenLineParams& params = {});

/// Points inside an axis-aligned box given in world coordinates (the global shift included),
/// bounds inclusive (SPEC §2, Fig 6.6c); an empty box selects nothing, infinite bounds are fine.
/// \throws InvalidInput for a NaN bound.
[[nodiscard]] Selection select_in_box(const ScanCloud& cloud, const BBox& box);

/// Points strictly on the positive side of the plane through `point` (world) with normal
/// `normal`: normal · (world - point) > 0 (SPEC §2, Fig 6.6c); points on the plane are not.
/// \throws InvalidInput for a zero or non-finite normal or a non-finite point.
[[nodiscard]] Selection select_halfspace(const ScanCloud& cloud, const Vec3d& point,
                                         const Vec3d& normal);

struct ComponentParams
{
    double radius = 0.0;            ///< points closer than this (strictly) are connected, >= 0;
                                    ///< 0 = derived: component_radius()
    std::uint32_t keep_largest = 1; ///< number of largest components that are not selected
};

/// The fields of ComponentParams (core/params.h).
template <class V>
void visit_params(ComponentParams& p, V&& v)
{
    v(p.radius, {.key = "radius",
                 .help = "Component linking radius (0: 3 x the spacing of the sparsest points)",
                 .min = 0.0,
                 .zero_derived = true,
                 .unit = Unit::Length,
                 .soft_max = 20});
    v(p.keep_largest, {.key = "keep_largest",
                       .help = "Components kept",
                       .min = 1.0,
                       .unit = Unit::Count,
                       .soft_max = 10});
}

/// The radius select_small_components() uses: params.radius, or when 0, 3 × the spacing where
/// the points are sparsest: in a scanner's frame (sampling_scale) the spacing at the 95th
/// percentile of the range, so the far half of a frame stays connected; else 3 × the median
/// spacing (median_spacing).
double component_radius(const ScanCloud& cloud, const ComponentParams& params);

/// \brief Partition deletion by connected component (Fig 6.6c): selects every point outside the
/// keep_largest largest components, e.g. platform points or stray fragments. Ties in size go to
/// the component holding the smaller point index. Expected O(n): a hash grid of cell = radius.
/// Reports to `progress` per block of cells.
/// \throws InvalidInput for a negative or non-finite radius, or when the default radius is 0
/// (the median point spacing is 0); Cancelled once `progress` is cancelled.
[[nodiscard]] Selection select_small_components(const ScanCloud& cloud,
                                                const ComponentParams& params = {},
                                                const Progress* progress = nullptr);

} // namespace colorsurf::scan
