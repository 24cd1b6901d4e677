// SPDX-License-Identifier: MIT
// Step "fit": B-spline curves through scan lines or a B-spline surface over the scan (SPEC §6).
// Adds JobState::fitted and leaves the points and the mesh as they are. Off by default.
#include "colorsurf/pipeline/steps/fit.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/memory.h"
#include "colorsurf/fit/evaluate.h"
#include "colorsurf/fit/fit_surface.h"
#include "colorsurf/fit/patches.h"
#include "colorsurf/pipeline/report.h"
#include "colorsurf/pipeline/steps/steps.h"

#include <algorithm>
#include <optional>
#include <string>
#include <string_view>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace colorsurf::pipeline
{
namespace
{

// The fits of one run and how they went.
struct FitRun
{
    Fitted fitted;
    std::size_t control_points = 0;
    fit::FitError error;
    std::size_t skipped_lines = 0;             ///< too few points for the degree, or degenerate
    std::size_t merged_duplicates = 0;         ///< consecutive points at one place, fitted once
    std::optional<fit::Resampling> resampling; ///< a surface's: the largest patch's grid
    fit::CurveFitParams resolved;
    std::size_t skipped_patches = 0; ///< too few line pieces for a surface
    std::size_t skipped_points = 0;  ///< in pieces or patches too small
};

// A line's finite points without consecutive repeats (cloud indices).
std::vector<std::uint32_t> distinct_points(const ScanCloud& cloud, std::size_t line,
                                           std::size_t& merged)
{
    std::vector<std::uint32_t> out;
    const auto [begin, end] = cloud.line_range(line);
    for (std::size_t i = begin; i < end; ++i)
    {
        if (!cloud.positions[i].allFinite())
            continue;
        if (!out.empty() && cloud.positions[i] == cloud.positions[out.back()])
        {
            ++merged;
            continue;
        }
        out.push_back(std::uint32_t(i));
    }
    return out;
}

// The mean color of the n points index(0) .. index(n - 1), when the cloud has colors.
template <class Index>
std::optional<Rgb8> mean_color(const ScanCloud& cloud, std::size_t n, Index index)
{
    if (!cloud.has_colors() || n == 0)
        return std::nullopt;
    double r = 0, g = 0, b = 0;
    for (std::size_t k = 0; k < n; ++k)
    {
        const Rgb8 c = cloud.colors[index(k)];
        r += c.r;
        g += c.g;
        b += c.b;
    }
    const double count = double(n);
    return Rgb8{std::uint8_t(std::lround(r / count)), std::uint8_t(std::lround(g / count)),
                std::uint8_t(std::lround(b / count))};
}

void fit_lines(const ScanCloud& cloud, const FitStepParams& p, FitRun& run)
{
    std::vector<std::size_t> lines;
    if (p.target == FitTarget::Curve)
    {
        if (p.line >= cloud.line_count())
            throw InvalidInput("fit --curve " + std::to_string(p.line) + ": the scan has " +
                               std::to_string(cloud.line_count()) + " lines (0 to " +
                               std::to_string(cloud.line_count() - 1) + ")");
        lines.push_back(p.line);
    }
    else
        for (std::size_t l = 0; l < cloud.line_count(); ++l)
            lines.push_back(l);
    std::vector<std::vector<std::uint32_t>> points(lines.size());
    std::vector<std::optional<fit::CurveFit>> fits(lines.size());
    std::vector<std::size_t> merged(lines.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lines.size()),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          std::vector<Vec3d> world;
                          for (std::size_t k = range.begin(); k != range.end(); ++k)
                          {
                              points[k] = distinct_points(cloud, lines[k], merged[k]);
                              world.clear();
                              for (const std::uint32_t i : points[k])
                                  world.push_back(cloud.world(i));
                              if (p.target == FitTarget::Curve) // its errors are the user's
                              {
                                  fits[k] = fit::fit_curve(world, p.fit);
                                  continue;
                              }
                              if (world.size() < std::size_t(p.fit.degree) + 1)
                                  continue;
                              try
                              {
                                  fits[k] = fit::fit_curve(world, p.fit);
                              }
                              catch (const InvalidInput&)
                              {
                                  // degenerate or too short for the asked control count
                              }
                          }
                      });
    double sum = 0.0;
    std::size_t counted = 0;
    TriMesh& sampled = run.fitted.sampled;
    sampled.origin = cloud.origin;
    for (std::size_t k = 0; k < lines.size(); ++k)
    {
        run.merged_duplicates += merged[k];
        if (!fits[k])
        {
            ++run.skipped_lines;
            continue;
        }
        fit::CurveFit& f = *fits[k];
        const std::vector<std::uint32_t>& line = points[k];
        f.curve.color = mean_color(cloud, line.size(), [&line](std::size_t j) { return line[j]; });
        run.control_points += f.curve.control.size();
        const std::size_t interior = points[k].size() > 2 ? points[k].size() - 2 : 0;
        sum += f.error.mean * double(interior);
        counted += interior;
        run.error.max = std::max(run.error.max, f.error.max);
        run.resolved = f.resolved;
        for (std::size_t j = 0; j < points[k].size(); ++j)
        {
            sampled.positions.push_back(
                (fit::evaluate(f.curve, f.params[j]) - cloud.origin).cast<float>());
            if (cloud.has_colors())
                sampled.colors.push_back(cloud.colors[points[k][j]]);
        }
        run.fitted.curves.push_back(std::move(f.curve));
    }
    run.error.mean = counted ? sum / double(counted) : 0.0;
    if (run.fitted.curves.empty())
        throw InvalidInput("fit --all-lines: no scan line has enough distinct points for a "
                           "B-spline of degree " +
                           std::to_string(p.fit.degree));
}

// One patch's surface (fit::scan_patches): its runs resampled to a grid and fitted; the
// surface evaluated on its grid goes into `sampled` as two triangles a cell.
struct PatchFit
{
    fit::Resampling resampling;
    fit::SurfaceFit fit;
};

// None when the patch's grid is too small for the degree (its stray pieces left out).
std::optional<PatchFit> fit_patch(const ScanCloud& cloud, const fit::ScanPatch& patch,
                                  const FitStepParams& p, bool closed, const Progress* progress)
{
    Keep keep(cloud.size(), 0);
    for (const auto& [b, e] : patch.runs)
        std::fill(keep.begin() + b, keep.begin() + e, std::uint8_t(1));
    const ScanCloud part = select_points(cloud, keep);
    std::optional<PatchFit> out = PatchFit{fit::resample_lines(part, p.columns, closed), {}};
    const fit::SurfaceGrid& grid = out->resampling.grid;
    if (grid.rows <= p.fit.degree || grid.cols <= p.fit.degree)
        return std::nullopt;
    out->fit = fit::fit_surface(grid, p.fit, progress);
    out->fit.surface.color = mean_color(part, part.size(), [](std::size_t i) { return i; });
    return out;
}

void add_sampled(const PatchFit& f, const Vec3d& origin, TriMesh& m)
{
    const fit::Resampling& r = f.resampling;
    const std::size_t rows = r.grid.rows, cols = r.grid.cols;
    const std::size_t first = m.positions.size();
    m.positions.resize(first + rows * cols);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, rows),
        [&](const tbb::blocked_range<std::size_t>& range)
        {
            for (std::size_t a = range.begin(); a != range.end(); ++a)
                for (std::size_t c = 0; c < cols; ++c)
                    m.positions[first + a * cols + c] =
                        (fit::evaluate(f.fit.surface, f.fit.params_u[a], f.fit.params_v[c]) -
                         origin)
                            .cast<float>();
        });
    m.colors.insert(m.colors.end(), r.colors.begin(), r.colors.end());
    const auto v = [cols, first](std::size_t row, std::size_t col)
    { return std::uint32_t(first + row * cols + col); };
    for (std::size_t a = 0; a + 1 < rows; ++a)
        for (std::size_t c = 0; c + 1 < cols; ++c)
        {
            m.faces.push_back({v(a, c), v(a + 1, c), v(a + 1, c + 1)});
            m.faces.push_back({v(a, c), v(a + 1, c + 1), v(a, c + 1)});
        }
}

// The bytes a surface fit holds at its peak per point of its grids (the grid, the fit's rows,
// the surface evaluated as a mesh and its copy for the writer): 79 to 100 measured on `colorsurf
// fit --surface` of 1.4 and 5.8 million grid points.
constexpr double kBytesPerGridPoint = 100.0;

// Refuses --columns that would make grids larger than memory holds, or more vertices than a mesh
// indexes, before any is made: each patch's grid has a row per line piece (one more when it
// closes round) and `columns` columns. Derived columns (0) come from the scan and are its size.
void check_grid_size(const ScanCloud& cloud, const fit::ScanPatches& patches,
                     const FitStepParams& p)
{
    if (p.columns == 0)
        return;
    double points = 0.0;
    for (const fit::ScanPatch& patch : patches.patches)
    {
        const bool closed =
            cloud.mode == ScanMode::Rotating && patch.runs.size() == cloud.line_count();
        points += double(patch.runs.size() + (closed ? 1 : 0)) * double(p.columns);
    }
    const std::string what =
        std::to_string(p.columns) + " would make grids of " + readable_count(points) + " points";
    constexpr std::string_view name = "FitStepParams.columns";
    require_vertices(points, name, "columns", what);
    require_memory(points * kBytesPerGridPoint, name, "columns", what);
}

// A surface per patch of the scan (fit::scan_patches): no surface spans a line break or a
// jump between lines, and short lines make a patch of their own.
void fit_scan_surface(const ScanCloud& cloud, const FitStepParams& p, FitRun& run,
                      const Progress* progress)
{
    const std::size_t order = std::size_t(p.fit.degree) + 1;
    const fit::ScanPatches patches = fit::scan_patches(cloud, order, order);
    check_grid_size(cloud, patches, p);
    TriMesh& m = run.fitted.sampled;
    m.origin = cloud.origin;
    double error_sum = 0.0, resample_sum = 0.0, resample_max = 0.0;
    std::size_t samples = 0, resampled = 0, most = 0;
    for (const fit::ScanPatch& patch : patches.patches)
    {
        // A patch of a rotating scan closes round when it holds a piece of every line.
        const bool closed =
            cloud.mode == ScanMode::Rotating && patch.runs.size() == cloud.line_count();
        std::optional<PatchFit> fitted = fit_patch(cloud, patch, p, closed, progress);
        if (!fitted)
        {
            ++run.skipped_patches;
            run.skipped_points += patch.points();
            continue;
        }
        PatchFit& f = *fitted;
        add_sampled(f, cloud.origin, m);
        const std::size_t n = f.resampling.grid.points.size();
        error_sum += f.fit.error.mean * double(n);
        samples += n;
        run.error.max = std::max(run.error.max, f.fit.error.max);
        resample_sum += f.resampling.error.mean * double(patch.points());
        resampled += patch.points();
        run.control_points += f.fit.surface.control.size();
        run.skipped_lines += f.resampling.skipped;
        resample_max = std::max(resample_max, f.resampling.error.max);
        if (patch.points() > most) // the largest patch's grid and parameters are reported
        {
            most = patch.points();
            run.resolved = f.fit.resolved_u;
            run.resampling = std::move(f.resampling);
        }
        run.fitted.surfaces.push_back(std::move(f.fit.surface));
    }
    if (run.fitted.surfaces.empty())
        throw InvalidInput("fit --surface: no patch of the scan makes a grid of at least " +
                           std::to_string(order) + " x " + std::to_string(order) +
                           " points, as a B-spline surface of degree " +
                           std::to_string(p.fit.degree) + " needs");
    run.error.mean = samples ? error_sum / double(samples) : 0.0;
    run.resampling->error.mean = resampled ? resample_sum / double(resampled) : 0.0;
    run.resampling->error.max = resample_max;
    run.skipped_patches += patches.skipped_patches;
    run.skipped_points += patches.skipped_points;
}

FitRun run_fit(const ScanCloud& cloud, const FitStepParams& p, const Progress* progress)
{
    FitRun run;
    if (p.target == FitTarget::Surface)
        fit_scan_surface(cloud, p, run, progress);
    else
        fit_lines(cloud, p, run);
    return run;
}

} // namespace

std::vector<CpnRow> cpn_table(const ScanCloud& cloud, const FitStepParams& params,
                              const std::vector<double>& percents)
{
    std::vector<CpnRow> rows;
    for (const double percent : percents)
    {
        FitStepParams p = params;
        p.fit.control_points = percent;
        p.fit.control_count = 0;
        auto [run, ms] = timed([&] { return run_fit(cloud, p, nullptr); });
        rows.push_back({percent, run.control_points, run.error.mean, run.error.max, ms});
    }
    return rows;
}

Step fit_step()
{
    return {
        .key = "fit",
        .title = "fit",
        .summary = "Fit B-spline curves to scan lines, or a B-spline surface to the scan",
        .details =
            "--curve LINE fits one line, --all-lines each line, --surface (default) a "
            "surface per patch of the scan (no patch spans a line break or a jump between "
            "lines; short lines make a patch of their own), each resampled to a grid "
            "(--columns) by arc length, or by sample index for an organized scan (PTX, PCD, "
            "depth frames); a rotating scan in one patch closes round. "
            "--control-points is a % of the data points (30-60 % fits well, thesis Table "
            "4.1; 100 interpolates); ends are interpolated, the rest by least squares. An IGES "
            "or DXF OUT holds the B-splines; any other format the fits evaluated (curves at "
            "their points, the surface as a mesh with the scan's colors). The JSON has "
            "mean_error (thesis 4.16), max_error and control_points.",
        .on_by_default = false,
        .needs_lines = false,
        .keeps_points = true,
        .defaults = [] { return StepParams(FitStepParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            const FitStepParams& p = params.as<FitStepParams>();
            FitRun run = run_fit(state.cloud, p, ctx.progress);
            FitStepParams resolved = p;
            resolved.fit = run.resolved;
            StepOutcome out;
            out.params = params_to_json(StepParams(resolved));
            out.extra = {{"curves", run.fitted.curves.size()},
                         {"surfaces", run.fitted.surfaces.size()},
                         {"control_points", run.control_points},
                         {"mean_error", run.error.mean},
                         {"max_error", run.error.max},
                         {"skipped_lines", run.skipped_lines},
                         {"merged_duplicates", run.merged_duplicates}};
            if (run.resampling)
            {
                const fit::Resampling& r = *run.resampling;
                out.extra["patches"] = run.fitted.surfaces.size();
                out.extra["skipped_patches"] = run.skipped_patches;
                out.extra["skipped_points"] = run.skipped_points;
                out.extra["grid"] = {r.grid.rows, r.grid.cols};
                out.extra["closed"] = r.closed;
                out.extra["resample_mean_error"] = r.error.mean;
                out.extra["resample_max_error"] = r.error.max;
                out.extra["reversed_lines"] = r.reversed;
            }
            if (run.skipped_points > 0)
                out.warnings.push_back(
                    std::to_string(run.skipped_points) + " points in " +
                    std::to_string(run.skipped_patches) +
                    " pieces of the scan between line breaks and jumps too small for a surface "
                    "of their own, left out");
            if (run.skipped_lines > 0)
                out.warnings.push_back(std::to_string(run.skipped_lines) +
                                       " scan lines too short or degenerate to fit, left out");
            state.fitted = std::move(run.fitted);
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
