// SPDX-License-Identifier: MIT
// Rigid registration of two partial scans: point-to-plane ICP, coarse to fine, robust to partial
// overlap, with an optional color term (colored ICP, Park, Zhou & Koltun, ICCV 2017).
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/types.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace colorsurf::align
{

/// What the registration minimizes.
enum class IcpMethod
{
    Auto,    ///< Colored when both scans have colors, else Plane
    Plane,   ///< point-to-plane distance to the target's tangent planes
    Colored, ///< point-to-plane plus the color difference on the target's tangent plane
};

constexpr std::array<EnumWord<IcpMethod>, 3> enum_words(IcpMethod)
{
    return {{{IcpMethod::Auto, "auto",
              "colored when both scans have colors, else plane (geometry alone slides where "
              "the overlap is a few planes: a wall and a floor)"},
             {IcpMethod::Plane, "plane", "point-to-plane distance (geometry only)"},
             {IcpMethod::Colored, "colored",
              "point-to-plane distance plus color (slides on no plane or surface of revolution "
              "whose colors differ)"}}};
}

struct IcpParams
{
    IcpMethod method = IcpMethod::Auto;
    /// Share λ of the color term in the colored energy (1 - λ) Σ (r_G / s)² + λ Σ (r_C / 0.1)²:
    /// the geometric residual r_G counted in target spacings s, the color residual r_C (gray,
    /// 0..1) in tenths of the full range. Only for method = colored.
    double color_weight = 0.03;
    /// Coarse-to-fine levels, >= 1: each samples both scans on voxels a quarter of its
    /// correspondence distance (never finer than the target's spacing), the distance shrinking
    /// geometrically from start_distance to max_distance.
    std::uint32_t levels = 4;
    /// Correspondence distance of the finest level; the reported overlap and RMS count pairs
    /// within it. 0 = 3 target spacings.
    double max_distance = 0.0;
    /// Correspondence distance of the coarsest level: about how far apart the initial pose may
    /// leave matching points. 0 = a tenth of the source's bounding-box diagonal.
    double start_distance = 0.0;
    std::uint32_t max_iterations = 40; ///< per level, >= 1
    /// A level ends when an iteration moves the source by less than this share of its
    /// bounding-box diagonal (any of its points, rotation included).
    double tolerance = 1e-7;
    std::uint32_t neighbors = 16; ///< neighbours of a target point for its normal and color
                                  ///< gradient (PCA), >= 5
};

template <class V>
void visit_params(IcpParams& p, V&& v)
{
    v(p.method, {.key = "method", .help = "What to minimize"});
    v(p.color_weight, {.key = "color_weight",
                       .help = "Share of the color term (colored ICP)",
                       .min = 0.0,
                       .max = 1.0,
                       .max_open = true,
                       .applies = "method=colored",
                       .unit = Unit::Fraction});
    v(p.levels, {.key = "levels",
                 .help = "Coarse-to-fine levels",
                 .min = 1.0,
                 .max = 12.0,
                 .unit = Unit::Count});
    v(p.max_distance, {.key = "max_distance",
                       .help = "Correspondence distance at the finest level (0: 3 spacings)",
                       .min = 0.0,
                       .zero_derived = true,
                       .unit = Unit::Length,
                       .soft_max = 20});
    v(p.start_distance,
      {.key = "start_distance",
       .help = "Correspondence distance at the coarsest level (0: a tenth of the source's size)",
       .min = 0.0,
       .zero_derived = true,
       .unit = Unit::Length,
       .soft_max = 200});
    v(p.max_iterations, {.key = "max_iterations",
                         .help = "Iterations per level at most",
                         .min = 1.0,
                         .max = 10000.0,
                         .unit = Unit::Count,
                         .soft_max = 200});
    v(p.tolerance, {.key = "tolerance",
                    .help = "A level ends when a step moves the source less than this share of "
                            "its size",
                    .min = 0.0,
                    .max = 0.1,
                    .min_open = true,
                    .unit = Unit::Fraction});
    v(p.neighbors, {.key = "neighbors",
                    .help = "Neighbours for target normals and color gradients",
                    .min = 5.0,
                    .max = 256.0,
                    .unit = Unit::Count,
                    .soft_max = 64});
}

/// What one level did.
struct IcpLevel
{
    double distance = 0.0;           ///< correspondence distance
    double voxel = 0.0;              ///< sampling voxel (0: every point)
    std::size_t source_points = 0;   ///< source points of the level's sample
    std::size_t target_points = 0;   ///< target points of the level's sample
    std::uint32_t iterations = 0;    ///< iterations run
    bool converged = false;          ///< ended by tolerance, not by max_iterations
    double rms = 0.0;                ///< of the inliers' point-to-plane distances at its end
    std::size_t correspondences = 0; ///< inlier pairs at its end
};

struct IcpResult
{
    /// Maps the source's world coordinates onto the target's: x_target = transform * x_source
    /// (the initial pose included).
    Mat4d transform = Mat4d::Identity();
    /// Root mean square of the point-to-plane distances of the inlier pairs (within max_distance
    /// and the robust kernel) at the final pose, scan units.
    double rms = 0.0;
    /// Share of the finest level's source sample with a target point within max_distance at the
    /// final pose: how much of the source the target covers.
    double overlap = 0.0;
    std::size_t correspondences = 0; ///< inlier pairs at the final pose
    std::uint32_t iterations = 0;    ///< over all levels
    bool converged = false;          ///< the finest level ended by tolerance
    double max_distance = 0.0;       ///< resolved
    double start_distance = 0.0;     ///< resolved
    double target_spacing = 0.0;     ///< the target's median spacing the defaults derive from
    std::vector<IcpLevel> levels;
    IcpMethod method = IcpMethod::Plane; ///< the method used (Auto resolved)
};

/// \brief Registers `source` onto `target` rigidly, starting from `initial` (source world to
/// target world), by point-to-plane ICP (Chen & Medioni 1992) coarse to fine, or colored ICP
/// (Park, Zhou & Koltun 2017) with method = colored.
/// \details Each level samples both scans on a voxel grid (the first point of each voxel, so
/// real points with their colors), pairs every source point with its nearest target point within
/// the level's distance (a k-d tree; in parallel), and solves the linearized least squares of
/// the 6 motion parameters, reweighted by Tukey's biweight at 4.685 robust sigmas of the
/// residuals (median absolute deviation): points of the source the target does not cover find
/// no pair or a far one and do not pull. Target normals (and the color gradients on the tangent
/// planes) come from a PCA of `neighbors` nearest target points, computed only for target
/// points that are paired; normals the target carries are used at its full resolution. Colors
/// count as gray (0.299 R + 0.587 G + 0.114 B); colored ICP needs colors on both scans.
/// Directions the surfaces leave unconstrained (a plane slides) are damped, never wild. Works
/// in double about the target's centre, so survey coordinates keep their precision. Results
/// are the same for any thread count.
/// \throws InvalidInput when a scan has fewer than 6 points, a position is not finite, the
/// initial pose is no rigid motion, colored ICP lacks colors, or a parameter is out of range.
/// \throws Cancelled when `progress` is cancelled.
[[nodiscard]] IcpResult register_icp(const ScanCloud& source, const ScanCloud& target,
                                     const Mat4d& initial = Mat4d::Identity(),
                                     const IcpParams& params = {},
                                     const Progress* progress = nullptr);

/// The rotation angle (degrees) and translation length between two rigid motions: how far an
/// estimate is from the truth.
struct PoseError
{
    double degrees = 0.0;
    double translation = 0.0;
};
PoseError pose_error(const Mat4d& estimate, const Mat4d& truth);

} // namespace colorsurf::align
