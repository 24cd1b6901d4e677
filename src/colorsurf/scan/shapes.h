// SPDX-License-Identifier: MIT
// RANSAC shape segmentation (issue 31): planes (a floor, a table top) or spheres found one after
// the other, largest first, so a step can remove them or keep only them.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace colorsurf::scan
{

enum class ShapeKind
{
    Plane,
    Sphere,
};

constexpr std::array<EnumWord<ShapeKind>, 2> enum_words(ShapeKind)
{
    return {{{ShapeKind::Plane, "plane", "planes: a floor, a table top, a wall"},
             {ShapeKind::Sphere, "sphere", "spheres: a ball"}}};
}

struct ShapeParams
{
    ShapeKind shape = ShapeKind::Plane;
    std::uint32_t count = 1; ///< shapes found one after the other, each the largest of the rest
    double threshold = 0.0;  ///< an inlier's largest distance to the shape, >= 0; 0 = derived
                             ///< from the data (see find_shapes)
    std::uint32_t min_points = 100; ///< a shape with fewer inliers is none (and the search stops)
    double min_share = 0.02;        ///< nor one with fewer than this share of the input points
    double max_angle = 30.0;   ///< degrees: with normals in the cloud, an inlier's normal is within
                               ///< this of the shape's (either way round); 0 = no normal check
    std::optional<Vec3d> axis; ///< planes only: a plane's normal lies within axis_angle of this
                               ///< direction (the floor: up), as PCL's perpendicular plane model
    double axis_angle = 10.0;  ///< degrees, with axis
    double confidence = 0.999; ///< the search stops once a better shape is this unlikely
    std::uint32_t max_iterations = 10000; ///< hypotheses per shape at most
    std::uint32_t seed = 1;               ///< same seed, same shapes (on any thread count)
};

/// The fields of ShapeParams (core/params.h).
template <class V>
void visit_params(ShapeParams& p, V&& v)
{
    v(p.shape, {.key = "shape", .help = "The shape to find"});
    v(p.count, {.key = "count",
                .help = "Shapes to find, one after the other, largest first",
                .min = 1.0,
                .max = 1000.0,
                .unit = Unit::Count,
                .soft_max = 10});
    v(p.threshold, {.key = "threshold",
                    .help = "Largest distance of an inlier to the shape (0: from the data, the "
                            "noise and spacing where each point is)",
                    .min = 0.0,
                    .zero_derived = true,
                    .unit = Unit::Length,
                    .soft_max = 20});
    v(p.min_points, {.key = "min_points",
                     .help = "A shape with fewer inliers is none",
                     .min = 3.0,
                     .unit = Unit::Count,
                     .soft_max = 10000});
    v(p.min_share, {.key = "min_share",
                    .help = "Nor one with fewer inliers than this share of the points",
                    .min = 0.0,
                    .max = 1.0,
                    .unit = Unit::Fraction});
    v(p.max_angle, {.key = "max_angle",
                    .help = "With normals: an inlier's normal within this angle of the shape's "
                            "(0: no normal check)",
                    .min = 0.0,
                    .max = 90.0,
                    .unit = Unit::Degrees});
    v(p.axis, {.key = "axis",
               .help = "Planes only: the plane's normal within axis_angle of this direction "
                       "(the floor: up)"});
    v(p.axis_angle, {.key = "axis_angle",
                     .help = "With axis: the largest angle between the normal and the axis",
                     .min = 0.0,
                     .max = 90.0,
                     .min_open = true,
                     .unit = Unit::Degrees});
    v(p.confidence, {.key = "confidence",
                     .help = "Stop once a larger shape is this unlikely",
                     .min = 0.0,
                     .max = 1.0,
                     .min_open = true,
                     .max_open = true,
                     .unit = Unit::Fraction});
    v(p.max_iterations, {.key = "max_iterations",
                         .help = "Hypotheses per shape at most",
                         .min = 1.0,
                         .unit = Unit::Count,
                         .soft_max = 100000});
    v(p.seed, {.key = "seed", .help = "Random seed: same seed, same shapes", .unit = Unit::None});
}

/// One shape found, in world coordinates (the cloud's origin added).
struct Shape
{
    ShapeKind kind = ShapeKind::Plane;
    Vec3d normal = Vec3d::UnitZ(); ///< plane: unit normal, normal · x + d = 0
    double d = 0.0;
    Vec3d center = Vec3d::Zero(); ///< sphere
    double radius = 0.0;
    std::size_t inliers = 0;
    double rms = 0.0;           ///< RMS distance of the inliers to the shape
    std::size_t hypotheses = 0; ///< hypotheses drawn for it
};

/// What find_shapes() found.
struct ShapeResult
{
    std::vector<Shape> shapes; ///< in the order found (largest first)
    /// Per point: the index in `shapes` of the shape it lies on, or kNoShape.
    std::vector<std::uint32_t> label;
    static constexpr std::uint32_t kNoShape = 0xFFFFFFFFu;
    Selection selected; ///< the points on a shape
    /// The parameters used; a threshold derived once for the whole cloud filled in (it stays 0
    /// where it follows the range from the sensor).
    ShapeParams params;
    double median_threshold = 0.0; ///< the median inlier distance allowed over the points
    bool by_range = false;         ///< the threshold follows the range from a sensor
};

/// \brief Finds up to params.count shapes one after the other (each the largest among the points
/// no earlier shape took), with at least max(min_points, min_share × size) inliers each.
/// \details MSAC: minimal samples (3 points for a plane, 4 for a sphere) from an evenly spread
/// subset of the remaining points (at most 10000), scored by the truncated squared distance,
/// hypotheses in parallel batches, as many as `confidence` asks for the best inlier share so far
/// (at least 64, at most max_iterations); then local optimization on all remaining points: a
/// least-squares refit on the inliers and the inliers found again, until they stop growing.
/// The derived threshold: in a sensor's frame (core/line_breaks.h, surface_steps), a point is an
/// inlier when its distance to the shape along its own ray is within 2 × the typical depth step
/// at its range, or its distance within 1 × the sample spacing there (noise and spacing grow
/// with range); otherwise 3 × the median spacing. A given threshold is one distance for every
/// point. With normals in the cloud and max_angle > 0, an inlier's normal also lies within
/// max_angle of the shape's. Deterministic: each hypothesis draws from its own stream seeded by
/// seed, the shape and its index, so the result is the same on any thread count. Reports to
/// `progress` per shape and per pass.
/// \throws InvalidInput for a field out of range, an axis of zero length or with a sphere;
/// Cancelled once `progress` is cancelled.
[[nodiscard]] ShapeResult find_shapes(const ScanCloud& cloud, const ShapeParams& params = {},
                                      const Progress* progress = nullptr);

} // namespace colorsurf::scan
