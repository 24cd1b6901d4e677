// SPDX-License-Identifier: MIT
// Fitting tensor-product B-spline surfaces to a grid of points (SPEC §6, thesis 4.18–4.21; The
// NURBS Book 9.2.5, 9.4.3), and resampling scan lines to such a grid by arc length.
#pragma once

#include "colorsurf/core/bspline.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/fit/fit_curve.h"

#include <cstdint>
#include <vector>

namespace colorsurf::fit
{

/// rows × cols points, row-major: points[r * cols + c]. A row is a scan line; its points run
/// along the surface's v, the rows along u.
struct SurfaceGrid
{
    std::size_t rows = 0;
    std::size_t cols = 0;
    std::vector<Vec3d> points;

    const Vec3d& at(std::size_t r, std::size_t c) const { return points[r * cols + c]; }
};

struct SurfaceFit
{
    BSplineSurface surface;
    std::vector<double> params_u; ///< ū_r of each row
    std::vector<double> params_v; ///< v̄_c of each column
    FitError error;               ///< |S(ū_r, v̄_c) − Q_rc|: mean and max over every point
    CurveFitParams resolved_u;    ///< control_count made concrete, along u (across the rows)
    CurveFitParams resolved_v;    ///< and along v
};

/// \brief Fits a B-spline surface to a grid (SPEC §6): the parameters of each direction
/// averaged over the grid's rows or columns, then two passes of curve fits on shared
/// parameters and knots — every row in v (one factored system for all), then every column of
/// those rows' control points in u. `params` holds for both directions (control_points is a %
/// of the rows and of the columns; 100 interpolates). Parallel over rows and columns;
/// identical for any thread count.
/// \throws InvalidInput for a grid smaller than (degree + 1)² or non-finite points,
/// Cancelled once `progress` is cancelled.
SurfaceFit fit_surface(const SurfaceGrid& grid, const CurveFitParams& params = {},
                       const Progress* progress = nullptr);

/// The error of `surface` at the grid's parameters.
FitError fit_error(const BSplineSurface& surface, const SurfaceGrid& grid,
                   std::span<const double> params_u, std::span<const double> params_v);

struct Resampling
{
    SurfaceGrid grid;
    std::vector<Rgb8> colors; ///< per grid point, along the line from its two neighbours (empty
                              ///< for a cloud without colors)
    /// How far the original points are from their line's resampled polyline at the same arc
    /// length: what resampling changed before any fit.
    FitError error;
    std::vector<std::uint32_t> lines; ///< the cloud's line of each grid row
    std::size_t reversed = 0;         ///< lines turned round to run like the one before
    std::size_t skipped = 0; ///< lines left out: fewer than 2 distinct points, or stray (fewer
                             ///< than a quarter of the median line's points)
    bool closed = false;     ///< the first line repeated as the last row
};

/// \brief Resamples each scan line to `columns` points evenly spaced by arc length (SPEC §6),
/// so lines of different lengths and point counts (and gaps, bridged straight) make a grid;
/// a line running against the one before is turned round, and stray lines (a quarter of the
/// median point count or less: broken lines, platform bits) are left out. An organized scan
/// (with sample indices: PTX, PCD, depth frames) is resampled by sample index instead, so each
/// column is one scanner column in every row. `columns` 0 = the median point count of the
/// lines (the sample-index range for an organized scan). `closed` (a rotating scan: the last line
/// neighbours the first) repeats the first line as the last row, so a surface through the grid
/// closes (C0 at the seam). World coordinates (the cloud's origin added). \throws InvalidInput when
/// fewer than 2 lines are left.
Resampling resample_lines(const ScanCloud& cloud, std::size_t columns = 0, bool closed = false);

} // namespace colorsurf::fit
