// SPDX-License-Identifier: MIT
#include "colorsurf/fit/fit_surface.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/progress_counter.h"
#include "colorsurf/fit/basis.h"
#include "colorsurf/fit/evaluate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace colorsurf::fit
{
namespace
{

double step_of(const Vec3d& a, const Vec3d& b, Parameterization method)
{
    const double d = (b - a).norm();
    if (method == Parameterization::Chord)
        return d;
    if (method == Parameterization::Centripetal)
        return std::sqrt(d);
    return d > 0.0 ? 1.0 : 0.0;
}

// The parameters of one direction: each line of points (`count` of them, the k-th point of
// line l at point(l, k)) parameterized on its own, then averaged over the lines (P&T 9.2.5).
// A line without length adds nothing; one with repeated points still counts.
template <class PointOf>
std::vector<double> average_params(std::size_t lines, std::size_t count, PointOf point,
                                   Parameterization method, const char* direction)
{
    std::vector<double> sum(count, 0.0);
    std::vector<double> line(count, 0.0);
    std::size_t used = 0;
    for (std::size_t l = 0; l < lines; ++l)
    {
        line[0] = 0.0;
        for (std::size_t k = 1; k < count; ++k)
            line[k] = line[k - 1] + step_of(point(l, k - 1), point(l, k), method);
        const double total = line[count - 1];
        if (!(total > 0.0))
            continue;
        for (std::size_t k = 0; k < count; ++k)
            sum[k] += line[k] / total;
        ++used;
    }
    if (used == 0)
        throw InvalidInput(std::string("B-spline surface fit: every ") + direction +
                           " of the grid has length 0");
    for (double& s : sum)
        s /= double(used);
    sum.front() = 0.0;
    sum.back() = 1.0;
    // Averaged parameters must still rise: a run of points repeated in every line cannot.
    for (std::size_t k = 1; k < count; ++k)
        if (!(sum[k] > sum[k - 1]))
            throw InvalidInput(std::string("B-spline surface fit: ") + direction + " points " +
                               std::to_string(k - 1) + " and " + std::to_string(k) +
                               " coincide on every line of the grid");
    return sum;
}

// The arc length of each point along its line, measured on the line with spikes filtered out
// (a median of 5 per coordinate, which keeps a monotone run's points where they are): a spike
// of height h adds 2h to the plain length and shifts every sample after it along the line, so
// the columns of neighbouring lines would no longer meet.
void robust_lengths(const std::vector<Vec3d>& line, std::vector<Vec3d>& median,
                    std::vector<double>& length)
{
    const std::size_t n = line.size();
    median.resize(n);
    for (std::size_t i = 0; i < n; ++i)
    {
        const std::size_t h = std::min<std::size_t>({2, i, n - 1 - i});
        for (int a = 0; a < 3; ++a)
        {
            std::array<double, 5> w{};
            for (std::size_t j = 0; j <= 2 * h; ++j)
                w[j] = line[i - h + j][a];
            std::nth_element(w.begin(), w.begin() + std::ptrdiff_t(h),
                             w.begin() + std::ptrdiff_t(2 * h + 1));
            median[i][a] = w[h];
        }
    }
    length.assign(n, 0.0);
    for (std::size_t i = 1; i < n; ++i)
        length[i] = length[i - 1] + (median[i] - median[i - 1]).norm();
}

} // namespace

FitError fit_error(const BSplineSurface& surface, const SurfaceGrid& grid,
                   std::span<const double> params_u, std::span<const double> params_v)
{
    // The grid's parameters are a tensor product too: each column's v basis once, then per
    // row its u basis folded into one homogeneous row of control points, which every column
    // reads with q + 1 terms (an evaluate() per point spent as long as the fit itself).
    const BSplineSurface& s = surface;
    const std::size_t p = std::size_t(s.degree_u);
    const std::size_t q = std::size_t(s.degree_v);
    std::vector<std::size_t> first_v(grid.cols);
    std::vector<double> basis_v(grid.cols * (q + 1));
    for (std::size_t c = 0; c < grid.cols; ++c)
    {
        const double v = std::clamp(params_v[c], domain_v(s).first, domain_v(s).second);
        const std::size_t span = find_span(s.knots_v, s.degree_v, s.count_v, v);
        first_v[c] = span - q;
        basis_functions(s.knots_v, s.degree_v, span, v, std::span(&basis_v[c * (q + 1)], q + 1));
    }
    std::vector<double> sums(grid.rows, 0.0);
    std::vector<double> maxima(grid.rows, 0.0);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, grid.rows),
        [&](const tbb::blocked_range<std::size_t>& range)
        {
            std::vector<Vec4d> row(s.count_v);
            std::array<double, kMaxDegree + 1> nu{};
            for (std::size_t r = range.begin(); r != range.end(); ++r)
            {
                const double u = std::clamp(params_u[r], domain_u(s).first, domain_u(s).second);
                const std::size_t span = find_span(s.knots_u, s.degree_u, s.count_u, u);
                basis_functions(s.knots_u, s.degree_u, span, u, std::span(nu.data(), p + 1));
                for (std::size_t j = 0; j < s.count_v; ++j)
                {
                    Vec4d sum = Vec4d::Zero();
                    for (std::size_t k = 0; k <= p; ++k)
                    {
                        const std::size_t index = (span - p + k) * s.count_v + j;
                        const double w = s.weights.empty() ? 1.0 : s.weights[index];
                        sum.head<3>() += nu[k] * w * s.control[index];
                        sum[3] += nu[k] * w;
                    }
                    row[j] = sum;
                }
                for (std::size_t c = 0; c < grid.cols; ++c)
                {
                    Vec4d point = Vec4d::Zero();
                    for (std::size_t l = 0; l <= q; ++l)
                        point += basis_v[c * (q + 1) + l] * row[first_v[c] + l];
                    const double d = (Vec3d(point.head<3>() / point[3]) - grid.at(r, c)).norm();
                    sums[r] += d;
                    maxima[r] = std::max(maxima[r], d);
                }
            }
        });
    FitError e;
    double sum = 0.0;
    for (std::size_t r = 0; r < grid.rows; ++r)
    {
        sum += sums[r];
        e.max = std::max(e.max, maxima[r]);
    }
    e.mean = grid.points.empty() ? 0.0 : sum / double(grid.points.size());
    return e;
}

SurfaceFit fit_surface(const SurfaceGrid& grid, const CurveFitParams& params,
                       const Progress* progress)
{
    if (params.degree < 1 || params.degree > std::uint32_t(kMaxDegree))
        throw InvalidInput("B-spline surface fit: --degree must be in [1, " +
                           std::to_string(kMaxDegree) + "], not " + std::to_string(params.degree));
    if (grid.points.size() != grid.rows * grid.cols)
        throw InvalidInput("B-spline surface fit: " + std::to_string(grid.points.size()) +
                           " points for a " + std::to_string(grid.rows) + " x " +
                           std::to_string(grid.cols) + " grid");
    for (std::size_t i = 0; i < grid.points.size(); ++i)
        if (!grid.points[i].allFinite())
            throw InvalidInput("B-spline surface fit: grid point " + std::to_string(i) +
                               " is not finite");
    SurfaceFit out;
    out.resolved_u = params;
    out.resolved_v = params;
    std::size_t count_u = 0;
    std::size_t count_v = 0;
    try
    {
        count_u = control_count(params, grid.rows);
        count_v = control_count(params, grid.cols);
    }
    catch (const InvalidInput& e)
    {
        throw InvalidInput(std::string("B-spline surface fit of a ") + std::to_string(grid.rows) +
                           " x " + std::to_string(grid.cols) + " grid: " + e.what());
    }
    out.resolved_u.control_count = std::uint32_t(count_u);
    out.resolved_v.control_count = std::uint32_t(count_v);

    const std::size_t rows = grid.rows;
    const std::size_t cols = grid.cols;
    out.params_v = average_params(
        rows, cols, [&](std::size_t r, std::size_t c) -> const Vec3d& { return grid.at(r, c); },
        params.param, "row");
    out.params_u = average_params(
        cols, rows, [&](std::size_t c, std::size_t r) -> const Vec3d& { return grid.at(r, c); },
        params.param, "column");

    BSplineSurface& s = out.surface;
    s.degree_u = int(params.degree);
    s.degree_v = int(params.degree);
    s.count_u = count_u;
    s.count_v = count_v;
    out.resolved_u.knots = knot_placement(params.knots, count_u, rows);
    out.resolved_v.knots = knot_placement(params.knots, count_v, cols);
    s.knots_u = knot_vector(out.params_u, s.degree_u, count_u, out.resolved_u.knots);
    s.knots_v = knot_vector(out.params_v, s.degree_v, count_v, out.resolved_v.knots);

    // Pass 1: each row fitted in v, one system for all rows.
    const FitSystem along_v(out.params_v, s.knots_v, s.degree_v);
    std::vector<Vec3d> intermediate(rows * count_v); // R_{r, j}
    // Counted in grid points solved for: rows × cols, then count_v columns of rows.
    detail::ProgressCounter counter(progress, "fitting the surface", rows * (cols + count_v));
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t r = range.begin(); r != range.end(); ++r)
                              along_v.solve(std::span(&grid.points[r * cols], cols),
                                            std::span(&intermediate[r * count_v], count_v));
                          counter.add(range.size() * cols);
                      });
    // Pass 2: each column of the rows' control points fitted in u.
    const FitSystem along_u(out.params_u, s.knots_u, s.degree_u);
    s.control.resize(count_u * count_v);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count_v),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          std::vector<Vec3d> column(rows);
                          std::vector<Vec3d> control(count_u);
                          for (std::size_t j = range.begin(); j != range.end(); ++j)
                          {
                              for (std::size_t r = 0; r < rows; ++r)
                                  column[r] = intermediate[r * count_v + j];
                              along_u.solve(column, control);
                              for (std::size_t i = 0; i < count_u; ++i)
                                  s.control[i * count_v + j] = control[i];
                          }
                          counter.add(range.size() * rows);
                      });
    for (const Vec3d& p : s.control)
        if (!p.allFinite())
            throw InvalidInput("B-spline surface fit: the grid does not determine the control "
                               "points; use fewer control points");
    out.error = fit_error(s, grid, out.params_u, out.params_v);
    return out;
}

Resampling resample_lines(const ScanCloud& cloud, std::size_t columns, bool closed)
{
    Resampling out;
    // The lines that have a length, and the median point count among them.
    std::vector<std::uint32_t> usable;
    std::vector<std::size_t> sizes;
    for (std::size_t l = 0; l < cloud.line_count(); ++l)
    {
        const auto [begin, end] = cloud.line_range(l);
        bool has_length = false;
        const Vec3f* first = nullptr;
        for (std::size_t i = begin; i < end && !has_length; ++i)
            if (cloud.positions[i].allFinite())
            {
                if (!first)
                    first = &cloud.positions[i];
                has_length = cloud.positions[i] != *first;
            }
        if (has_length)
        {
            usable.push_back(std::uint32_t(l));
            sizes.push_back(end - begin);
        }
        else
            ++out.skipped;
    }
    std::size_t median = 0;
    if (!sizes.empty())
    {
        std::vector<std::size_t> sorted = sizes;
        std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2),
                         sorted.end());
        median = sorted[sorted.size() / 2];
    }
    // Stray lines would pull the surface to wherever they lie.
    std::vector<std::uint32_t> kept;
    for (std::size_t k = 0; k < usable.size(); ++k)
        if (4 * sizes[k] > median)
            kept.push_back(usable[k]);
    out.skipped += usable.size() - kept.size();
    usable = std::move(kept);
    if (usable.size() < 2)
        throw InvalidInput("resampling scan lines to a grid: needs at least 2 lines with 2 "
                           "distinct points, the scan has " +
                           std::to_string(usable.size()));
    // An organized scan (PTX, PCD, depth frames: sample indices) lines up by sample: column c
    // of every row is the same scanner column, with missing samples bridged; arc length would
    // shift every column after a gap or a depth jump. Others line up by arc length.
    const bool by_index = cloud.has_sample_index();
    double first_sample = std::numeric_limits<double>::infinity();
    double last_sample = -std::numeric_limits<double>::infinity();
    if (by_index)
        for (const std::uint32_t l : usable)
        {
            const auto [begin, end] = cloud.line_range(l);
            for (std::size_t i = begin; i < end; ++i)
            {
                first_sample = std::min(first_sample, double(cloud.sample_index[i]));
                last_sample = std::max(last_sample, double(cloud.sample_index[i]));
            }
        }
    if (columns == 0)
        columns = std::max<std::size_t>(
            by_index ? std::size_t(last_sample - first_sample) + 1 : median, 2);
    if (closed)
        usable.push_back(usable.front());
    out.closed = closed;
    if (columns < 2)
        throw InvalidInput("resampling scan lines to a grid: needs at least 2 columns");
    SurfaceGrid& grid = out.grid;
    grid.rows = usable.size();
    grid.cols = columns;
    grid.points.resize(grid.rows * columns);
    out.lines = usable;

    const bool colored = cloud.has_colors();
    if (colored)
        out.colors.resize(grid.points.size());
    std::vector<Vec3d> line;
    std::vector<Rgb8> line_colors;
    std::vector<double> length; // each point's parameter: robust arc length, or sample index
    std::vector<Vec3d> smoothed;
    double sum = 0.0;
    std::size_t counted = 0;
    Vec3d previous_direction = Vec3d::Zero();
    for (std::size_t row = 0; row < grid.rows; ++row)
    {
        const auto [begin, end] = cloud.line_range(usable[row]);
        line.clear();
        line_colors.clear();
        length.clear();
        for (std::size_t i = begin; i < end; ++i)
            if (cloud.positions[i].allFinite())
            {
                line.push_back(cloud.world(i));
                if (colored)
                    line_colors.push_back(cloud.colors[i]);
                if (by_index)
                    length.push_back(double(cloud.sample_index[i]));
            }
        double t0 = first_sample;
        double t1 = last_sample;
        if (!by_index)
        {
            const Vec3d direction = line.back() - line.front();
            if (direction.dot(previous_direction) < 0.0)
            {
                std::reverse(line.begin(), line.end());
                std::reverse(line_colors.begin(), line_colors.end());
                ++out.reversed;
            }
            previous_direction = line.back() - line.front();
            robust_lengths(line, smoothed, length);
            t0 = 0.0;
            t1 = length.back();
        }
        Vec3d* samples = &grid.points[row * columns];
        std::size_t segment = 0;
        for (std::size_t c = 0; c < columns; ++c)
        {
            const double t = t0 + (t1 - t0) * double(c) / double(columns - 1);
            while (segment + 2 < line.size() && length[segment + 1] < t)
                ++segment;
            const double span = length[segment + 1] - length[segment];
            const double a = span > 0.0 ? std::clamp((t - length[segment]) / span, 0.0, 1.0) : 0.0;
            samples[c] = (1.0 - a) * line[segment] + a * line[segment + 1];
            if (colored)
            {
                const Rgb8 x = line_colors[segment], y = line_colors[segment + 1];
                auto mix = [a](std::uint8_t u, std::uint8_t w)
                { return std::uint8_t(std::lround((1.0 - a) * u + a * w)); };
                out.colors[row * columns + c] = {mix(x.r, y.r), mix(x.g, y.g), mix(x.b, y.b)};
            }
        }
        if (!by_index)
            samples[columns - 1] = line.back();
        // Each original point against the resampled segment at its parameter.
        const double step = (t1 - t0) / double(columns - 1);
        for (std::size_t i = 0; i < line.size(); ++i)
        {
            const std::size_t c =
                step > 0.0 ? std::min(std::size_t((length[i] - t0) / step), columns - 2) : 0;
            const Vec3d a = samples[c];
            const Vec3d ab = samples[c + 1] - a;
            const double ab2 = ab.squaredNorm();
            const double t = ab2 > 0.0 ? std::clamp((line[i] - a).dot(ab) / ab2, 0.0, 1.0) : 0.0;
            const double d = (line[i] - (a + t * ab)).norm();
            sum += d;
            out.error.max = std::max(out.error.max, d);
            ++counted;
        }
    }
    out.error.mean = counted ? sum / double(counted) : 0.0;
    return out;
}

} // namespace colorsurf::fit
