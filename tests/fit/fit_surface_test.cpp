// SPDX-License-Identifier: MIT
// Surface fitting (SPEC §6, thesis 4.18–4.21): an analytic patch recovered, interpolation
// through every grid point, error falling with the control points, scan lines of different
// lengths and directions resampled to a grid, the same surface for any thread count.
#include "colorsurf/core/error.h"
#include "colorsurf/fit/evaluate.h"
#include "colorsurf/fit/fit_surface.h"

#include <cmath>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <limits>
#include <random>
#include <tbb/global_control.h>
#include <vector>

namespace colorsurf::fit
{
namespace
{

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

double bicubic(double x, double y)
{
    return 0.3 * x * x * x - 0.5 * x * y * y + 0.2 * x * x * y * y * y + y - 0.1;
}

SurfaceGrid grid_of(std::size_t rows, std::size_t cols, auto&& f)
{
    SurfaceGrid g{.rows = rows, .cols = cols};
    for (std::size_t r = 0; r < rows; ++r)
        for (std::size_t c = 0; c < cols; ++c)
            g.points.push_back(f(double(r) / double(rows - 1), double(c) / double(cols - 1)));
    return g;
}

TEST(FitSurface, ABicubicPatchIsRecoveredAtAnyControlCount)
{
    // (x, y, f(x, y)) with f of degree 3 in each variable on an even grid: uniform parameters
    // are x and y, and the tensor-product cubics reproduce f whatever the knots.
    const SurfaceGrid g =
        grid_of(40, 50, [](double x, double y) { return Vec3d(x, y, bicubic(x, y)); });
    for (const double cpn : {10.0, 30.0, 100.0})
    {
        const SurfaceFit fit =
            fit_surface(g, {.control_points = cpn, .param = Parameterization::Uniform});
        ASSERT_NO_THROW(validate(fit.surface));
        EXPECT_EQ(fit.surface.count_u, std::size_t(std::round(cpn / 100.0 * 40.0)));
        EXPECT_EQ(fit.surface.count_v, std::size_t(std::round(cpn / 100.0 * 50.0)));
        EXPECT_LT(fit.error.max, 1e-12) << cpn;
        for (int s = 0; s < 200; ++s)
        {
            const double x = (s % 17) / 16.0;
            const double y = (s % 23) / 22.0;
            const Vec3d p = evaluate(fit.surface, x, y);
            EXPECT_LT((p - Vec3d(x, y, bicubic(x, y))).norm(), 1e-12);
        }
    }
}

TEST(FitSurface, InterpolationPassesEveryPointAndApproximationErrorFalls)
{
    // A curved, noisy patch: part of a cylinder with ripples.
    std::mt19937 rng(8);
    std::normal_distribution<double> noise(0.0, 0.002);
    const SurfaceGrid g = grid_of(60, 80,
                                  [&](double a, double b)
                                  {
                                      const double t = 2.0 * a;
                                      return Vec3d(std::cos(t), std::sin(t) + noise(rng),
                                                   3.0 * b + 0.05 * std::sin(20.0 * b));
                                  });
    const SurfaceFit exact = fit_surface(g, {.control_points = 100.0});
    EXPECT_LT(exact.error.max, 1e-9);
    double previous = std::numeric_limits<double>::infinity();
    for (const double cpn : {5.0, 10.0, 20.0, 40.0, 60.0})
    {
        const SurfaceFit fit = fit_surface(g, {.control_points = cpn});
        EXPECT_LT(fit.error.mean, previous) << cpn;
        EXPECT_LE(fit.error.mean, fit.error.max);
        previous = fit.error.mean;
    }
    // At 20 % the ripples are followed: the mean error is within a few noise sigmas.
    EXPECT_LT(fit_surface(g, {.control_points = 20.0}).error.mean, 0.006);
}

TEST(FitSurface, SameSurfaceForAnyThreadCount)
{
    const SurfaceGrid g = grid_of(
        50, 70, [](double a, double b) { return Vec3d(a, b, std::sin(5 * a) * std::cos(3 * b)); });
    const SurfaceFit many = fit_surface(g, {.control_points = 30.0});
    SurfaceFit one;
    {
        tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
        one = fit_surface(g, {.control_points = 30.0});
    }
    ASSERT_EQ(one.surface.control.size(), many.surface.control.size());
    for (std::size_t i = 0; i < one.surface.control.size(); ++i)
        EXPECT_EQ(one.surface.control[i], many.surface.control[i]);
    EXPECT_EQ(one.error.mean, many.error.mean);
}

TEST(FitSurface, BadGridsAreClearErrors)
{
    const SurfaceGrid small = grid_of(3, 10, [](double a, double b) { return Vec3d(a, b, 0); });
    EXPECT_THAT([&] { fit_surface(small); },
                ThrowsMessage<InvalidInput>(HasSubstr("3 x 10 grid: B-spline fit: degree 3 needs "
                                                      "at least 4 points, got 3")));
    SurfaceGrid nan = grid_of(5, 5, [](double a, double b) { return Vec3d(a, b, 0); });
    nan.points[7].z() = std::numeric_limits<double>::infinity();
    EXPECT_THAT([&] { fit_surface(nan); },
                ThrowsMessage<InvalidInput>(HasSubstr("grid point 7 is not finite")));
    const SurfaceGrid flat_rows = grid_of(6, 6, [](double a, double) { return Vec3d(a, 0, 0); });
    EXPECT_THAT([&] { fit_surface(flat_rows); },
                ThrowsMessage<InvalidInput>(HasSubstr("every row of the grid has length 0")));
}

ScanCloud lines_cloud(const std::vector<std::vector<Vec3d>>& lines)
{
    ScanCloud c;
    for (const auto& line : lines)
    {
        for (const Vec3d& p : line)
            c.positions.push_back(p.cast<float>());
        c.end_line();
    }
    return c;
}

TEST(ResampleLines, LinesOfDifferentCountsAndDirectionsMakeOneGrid)
{
    // Straight lines across a plane, 7 to 40 unevenly spaced points, every other one reversed.
    std::vector<std::vector<Vec3d>> lines;
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int l = 0; l < 12; ++l)
    {
        const std::size_t n = 7 + std::size_t(l) * 3;
        std::vector<double> xs = {0.0, 4.0};
        for (std::size_t k = 2; k < n; ++k)
            xs.push_back(4.0 * unit(rng));
        std::sort(xs.begin(), xs.end());
        std::vector<Vec3d> line;
        for (const double x : xs)
            line.emplace_back(x, 0.5 * double(l), 1.0);
        if (l % 2)
            std::reverse(line.begin(), line.end());
        lines.push_back(line);
    }
    lines.push_back({{1, 1, 1}}); // a stray one-point line
    const Resampling r = resample_lines(lines_cloud(lines), 21);
    EXPECT_EQ(r.grid.rows, 12u);
    EXPECT_EQ(r.grid.cols, 21u);
    EXPECT_EQ(r.skipped, 1u);
    EXPECT_EQ(r.reversed, 6u);
    EXPECT_LT(r.error.max, 1e-6); // straight lines lose nothing
    for (std::size_t row = 0; row < r.grid.rows; ++row)
        for (std::size_t c = 0; c < 21; ++c)
            EXPECT_LT((r.grid.at(row, c) - Vec3d(0.2 * double(c), 0.5 * double(row), 1.0)).norm(),
                      1e-6);
    // The median point count is the default column count.
    EXPECT_EQ(resample_lines(lines_cloud(lines)).grid.cols, 7u + 6u * 3u);
    // A stray line (a quarter of the median's points or less) is left out; a closed scan
    // repeats its first line as the last row.
    lines.insert(lines.begin() + 5, {{9, 9, 9}, {9, 10, 9}, {9, 11, 9}, {9, 12, 9}, {9, 13, 9}});
    const Resampling closed = resample_lines(lines_cloud(lines), 21, true);
    EXPECT_EQ(closed.skipped, 2u);
    ASSERT_EQ(closed.grid.rows, 13u);
    EXPECT_TRUE(closed.closed);
    EXPECT_EQ(closed.lines.front(), closed.lines.back());
    for (std::size_t c = 0; c < 21; ++c)
        EXPECT_EQ(closed.grid.at(12, c), closed.grid.at(0, c));
}

TEST(ResampleLines, AnOrganizedScanLinesUpBySampleIndexAcrossGapsAndJumps)
{
    // Rows of pixels 0..20 at x = pixel; row 3 misses pixels 5..9, row 5 starts at pixel 4 and
    // has a depth jump at pixel 12 (arc length would shift every column after it).
    ScanCloud c;
    for (std::uint32_t row = 0; row < 8; ++row)
    {
        for (std::uint32_t px = 0; px <= 20; ++px)
        {
            if ((row == 3 && px >= 5 && px <= 9) || (row == 5 && px < 4))
                continue;
            const float z = row == 5 && px >= 12 ? 30.0f : 10.0f;
            c.positions.emplace_back(float(px), float(row), z);
            c.sample_index.push_back(px);
        }
        c.end_line();
    }
    const Resampling r = resample_lines(c);
    ASSERT_EQ(r.grid.cols, 21u); // the pixel range
    ASSERT_EQ(r.grid.rows, 8u);
    for (std::size_t row = 0; row < 8; ++row)
        for (std::size_t col = 0; col < 21; ++col)
        {
            const Vec3d p = r.grid.at(row, col);
            // Before its first sample a row is held there; the jump's bridged column aside,
            // every column is its pixel.
            const double x = row == 5 && col < 4 ? 4.0 : double(col);
            if (!(row == 5 && col == 11))
            {
                EXPECT_DOUBLE_EQ(p.x(), x) << row << " " << col;
            }
            EXPECT_DOUBLE_EQ(p.y(), double(row));
        }
    EXPECT_EQ(r.reversed, 0u);
}

TEST(ResampleLines, CurvedLinesReportWhatResamplingChangedAndFitASurface)
{
    // Arcs of a cylinder scanned line by line; the fit of the resampled grid stays on it.
    std::vector<std::vector<Vec3d>> lines;
    for (int l = 0; l < 30; ++l)
    {
        std::vector<Vec3d> line;
        const int n = 40 + l;
        for (int k = 0; k < n; ++k)
        {
            const double t = 1.5 * k / (n - 1);
            line.emplace_back(10 * std::cos(t), 10 * std::sin(t), 0.4 * l);
        }
        lines.push_back(line);
    }
    const Resampling r = resample_lines(lines_cloud(lines), 50);
    EXPECT_GT(r.error.max, 0.0);
    EXPECT_LT(r.error.max, 0.01); // chords of ~0.3 on a radius of 10: sagitta ~1e-3
    const SurfaceFit fit = fit_surface(r.grid, {.control_points = 40.0});
    for (int s = 0; s <= 20; ++s)
        for (int t = 0; t <= 20; ++t)
        {
            const Vec3d p = evaluate(fit.surface, s / 20.0, t / 20.0);
            EXPECT_NEAR(std::hypot(p.x(), p.y()), 10.0, 0.01);
        }
    EXPECT_THAT(
        [&] {
            resample_lines(lines_cloud({{{0, 0, 0}, {1, 0, 0}}}));
        },
        ThrowsMessage<InvalidInput>(HasSubstr("needs at least 2 lines")));
}

} // namespace
} // namespace colorsurf::fit
