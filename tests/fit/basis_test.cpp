// SPDX-License-Identifier: MIT
// B-spline basis and evaluation (SPEC §6): the fast algorithms of fit/ against the definitions
// they replace (Cox–de Boor's recursion, the sum over every control point), the exact circle a
// rational quadratic makes, derivatives against finite differences, and knot insertion that
// leaves the shape alone.
#include "colorsurf/core/error.h"
#include "colorsurf/fit/basis.h"
#include "colorsurf/fit/evaluate.h"

#include <cmath>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <numbers>
#include <random>
#include <vector>

namespace colorsurf::fit
{
namespace
{

// N_{i,p}(u) by the recursion (4.3), with 0/0 = 0 and the last span closed at the domain's end.
double cox_de_boor(const std::vector<double>& u, std::size_t i, int p, double t, double end)
{
    if (p == 0)
    {
        if (u[i] <= t && t < u[i + 1])
            return 1.0;
        // The domain's end belongs to the last non-empty span.
        return t == end && u[i] < u[i + 1] && u[i + 1] == end ? 1.0 : 0.0;
    }
    double a = 0.0;
    double b = 0.0;
    if (u[i + std::size_t(p)] > u[i])
        a = (t - u[i]) / (u[i + std::size_t(p)] - u[i]) * cox_de_boor(u, i, p - 1, t, end);
    if (u[i + std::size_t(p) + 1] > u[i + 1])
        b = (u[i + std::size_t(p) + 1] - t) / (u[i + std::size_t(p) + 1] - u[i + 1]) *
            cox_de_boor(u, i + 1, p - 1, t, end);
    return a + b;
}

// A clamped knot vector with random interior knots, some repeated.
std::vector<double> random_knots(std::mt19937& rng, int p, std::size_t count)
{
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<double> interior(count - std::size_t(p) - 1);
    for (double& k : interior)
        k = std::round(unit(rng) * 20.0) / 20.0; // a coarse grid: repeats happen
    std::sort(interior.begin(), interior.end());
    // At most p repeats of one knot, and none at the ends.
    for (double& k : interior)
        k = std::clamp(k, 0.05, 0.95);
    std::vector<double> knots(std::size_t(p) + 1, 0.0);
    knots.insert(knots.end(), interior.begin(), interior.end());
    knots.insert(knots.end(), std::size_t(p) + 1, 1.0);
    return knots;
}

BSplineCurve random_curve(std::mt19937& rng, int p, std::size_t count, bool rational)
{
    std::uniform_real_distribution<double> coord(-1.0, 1.0);
    std::uniform_real_distribution<double> weight(0.3, 3.0);
    BSplineCurve c;
    c.degree = p;
    c.knots = random_knots(rng, p, count);
    for (std::size_t i = 0; i < count; ++i)
    {
        c.control.emplace_back(coord(rng), coord(rng), coord(rng));
        if (rational)
            c.weights.push_back(weight(rng));
    }
    return c;
}

bool knot_runs_at_most(const std::vector<double>& knots, int p)
{
    for (std::size_t i = std::size_t(p) + 1; i + std::size_t(p) + 1 < knots.size(); ++i)
        if (std::count(knots.begin(), knots.end(), knots[i]) > p)
            return false;
    return true;
}

TEST(BSplineBasis, FastBasisEqualsTheRecursionAndSumsToOne)
{
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int p = 1; p <= 5; ++p)
        for (int trial = 0; trial < 20; ++trial)
        {
            const std::size_t count = std::size_t(p) + 1 + std::size_t(trial % 7);
            const std::vector<double> knots = random_knots(rng, p, count);
            if (!knot_runs_at_most(knots, p))
                continue;
            for (int s = 0; s <= 40; ++s)
            {
                const double u = s == 40 ? 1.0 : unit(rng);
                const std::size_t span = find_span(knots, p, count, u);
                ASSERT_LE(knots[span], u);
                ASSERT_LT(knots[span], knots[span + 1]);
                std::vector<double> n(std::size_t(p) + 1);
                basis_functions(knots, p, span, u, n);
                double sum = 0.0;
                for (std::size_t j = 0; j <= std::size_t(p); ++j)
                {
                    EXPECT_GE(n[j], -1e-15);
                    EXPECT_NEAR(n[j], cox_de_boor(knots, span - std::size_t(p) + j, p, u, 1.0),
                                1e-13)
                        << "p " << p << " u " << u;
                    sum += n[j];
                }
                EXPECT_NEAR(sum, 1.0, 1e-14);
                // Every other basis function is zero there.
                for (std::size_t i = 0; i < count; ++i)
                {
                    if (i + std::size_t(p) < span || i > span)
                    {
                        EXPECT_EQ(cox_de_boor(knots, i, p, u, 1.0), 0.0);
                    }
                }
            }
        }
}

TEST(BSplineBasis, DerivativesMatchFiniteDifferencesOfTheBasis)
{
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> unit(0.02, 0.98);
    for (int p = 1; p <= 4; ++p)
    {
        const std::size_t count = std::size_t(p) + 5;
        const std::vector<double> knots = random_knots(rng, p, count);
        for (int s = 0; s < 30; ++s)
        {
            const double u = unit(rng);
            const std::size_t span = find_span(knots, p, count, u);
            const double h = 1e-6;
            if (!(knots[span] < u - h && u + h < knots[span + 1]))
                continue; // a difference across a knot sees the kink
            const std::size_t w = std::size_t(p) + 1;
            std::vector<double> d(3 * w);
            basis_derivatives(knots, p, span, u, 2, d);
            std::vector<double> lo(w), hi(w), mid(w);
            basis_functions(knots, p, span, u - h, lo);
            basis_functions(knots, p, span, u + h, hi);
            basis_functions(knots, p, span, u, mid);
            double first_sum = 0.0;
            for (std::size_t j = 0; j < w; ++j)
            {
                EXPECT_NEAR(d[j], mid[j], 1e-14);
                EXPECT_NEAR(d[w + j], (hi[j] - lo[j]) / (2 * h), 1e-5 * (1 + std::abs(d[w + j])));
                if (p >= 2)
                    EXPECT_NEAR(d[2 * w + j], (hi[j] - 2 * mid[j] + lo[j]) / (h * h),
                                2e-2 * (1 + std::abs(d[2 * w + j])));
                else
                    EXPECT_EQ(d[2 * w + j], 0.0); // above the degree
                first_sum += d[w + j];
            }
            EXPECT_NEAR(first_sum, 0.0, 1e-9); // the derivative of a partition of unity
        }
    }
}

TEST(BSplineEvaluate, EqualsTheSumOverEveryControlPoint)
{
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (const bool rational : {false, true})
        for (int p = 1; p <= 4; ++p)
        {
            const BSplineCurve c = random_curve(rng, p, std::size_t(p) + 6, rational);
            if (!knot_runs_at_most(c.knots, p))
                continue;
            for (int s = 0; s < 25; ++s)
            {
                const double u = unit(rng);
                Vec3d sum = Vec3d::Zero();
                double w = 0.0;
                for (std::size_t i = 0; i < c.control.size(); ++i)
                {
                    const double n =
                        cox_de_boor(c.knots, i, p, u, 1.0) * (rational ? c.weights[i] : 1.0);
                    sum += n * c.control[i];
                    w += n;
                }
                EXPECT_LT((evaluate(c, u) - sum / w).norm(), 1e-13);
            }
        }
}

// The unit circle as a rational quadratic with nine control points (P&T Ex. 7.2).
BSplineCurve unit_circle()
{
    const double r = std::numbers::sqrt2 / 2.0;
    BSplineCurve c;
    c.degree = 2;
    c.knots = {0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1};
    c.control = {{1, 0, 0},   {1, 1, 0},  {0, 1, 0},  {-1, 1, 0}, {-1, 0, 0},
                 {-1, -1, 0}, {0, -1, 0}, {1, -1, 0}, {1, 0, 0}};
    c.weights = {1, r, 1, r, 1, r, 1, r, 1};
    return c;
}

TEST(BSplineEvaluate, ARationalQuadraticIsAnExactCircleAndItsTangentIsTangent)
{
    const BSplineCurve c = unit_circle();
    ASSERT_NO_THROW(validate(c));
    for (int s = 0; s <= 1000; ++s)
    {
        const double u = s / 1000.0;
        const Vec3d p = evaluate(c, u);
        EXPECT_NEAR(p.norm(), 1.0, 1e-12) << u;
        EXPECT_EQ(p.z(), 0.0);
        std::array<Vec3d, 2> d;
        derivatives(c, u, d);
        EXPECT_LT((d[0] - p).norm(), 1e-14);
        EXPECT_NEAR(d[1].dot(p), 0.0, 1e-10) << u; // the tangent is perpendicular to the radius
    }
    // The quarter points are exact.
    EXPECT_LT((evaluate(c, 0.25) - Vec3d(0, 1, 0)).norm(), 1e-15);
    EXPECT_LT((evaluate(c, 0.5) - Vec3d(-1, 0, 0)).norm(), 1e-15);
}

TEST(BSplineEvaluate, RationalDerivativesMatchFiniteDifferences)
{
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> unit(0.05, 0.95);
    for (int p = 2; p <= 4; ++p)
    {
        const BSplineCurve c = random_curve(rng, p, std::size_t(p) + 4, true);
        for (int s = 0; s < 20; ++s)
        {
            const double u = unit(rng);
            const double h = 1e-6;
            std::array<Vec3d, 3> d;
            derivatives(c, u, d);
            const Vec3d lo = evaluate(c, u - h), hi = evaluate(c, u + h), mid = evaluate(c, u);
            const double scale = 1.0 + d[1].norm();
            // Skip samples next to a knot, where the second derivative jumps.
            const std::size_t span = find_span(c.knots, p, c.control.size(), u);
            if (!(c.knots[span] < u - h && u + h < c.knots[span + 1]))
                continue;
            EXPECT_LT((d[1] - (hi - lo) / (2 * h)).norm(), 1e-5 * scale);
            EXPECT_LT((d[2] - (hi - 2 * mid + lo) / (h * h)).norm(), 5e-2 * (1 + d[2].norm()));
        }
    }
}

TEST(BSplineEvaluate, SurfaceNormalsAndPartialsMatchFiniteDifferences)
{
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> coord(-1.0, 1.0);
    std::uniform_real_distribution<double> unit(0.05, 0.95);
    for (const bool rational : {false, true})
    {
        BSplineSurface s;
        s.degree_u = 3;
        s.degree_v = 2;
        s.count_u = 6;
        s.count_v = 5;
        s.knots_u = {0, 0, 0, 0, 0.3, 0.6, 1, 1, 1, 1};
        s.knots_v = {0, 0, 0, 0.4, 0.7, 1, 1, 1};
        for (std::size_t i = 0; i < s.count_u; ++i)
            for (std::size_t j = 0; j < s.count_v; ++j)
            {
                s.control.emplace_back(double(i), double(j), coord(rng));
                if (rational)
                    s.weights.push_back(0.5 + 0.25 * double((i + j) % 4));
            }
        ASSERT_NO_THROW(validate(s));
        for (int k = 0; k < 20; ++k)
        {
            const double u = unit(rng), v = unit(rng), h = 1e-6;
            const SurfacePoint sp = evaluate_with_derivatives(s, u, v);
            const Vec3d du = (evaluate(s, u + h, v) - evaluate(s, u - h, v)) / (2 * h);
            const Vec3d dv = (evaluate(s, u, v + h) - evaluate(s, u, v - h)) / (2 * h);
            EXPECT_LT((sp.du - du).norm(), 1e-5 * (1 + du.norm()));
            EXPECT_LT((sp.dv - dv).norm(), 1e-5 * (1 + dv.norm()));
            EXPECT_NEAR(sp.normal().norm(), 1.0, 1e-12);
            EXPECT_NEAR(sp.normal().dot(du), 0.0, 1e-5 * du.norm());
        }
    }
}

TEST(BSplineKnotInsertion, KeepsTheShapeOfPlainAndRationalCurves)
{
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (const bool rational : {false, true})
        for (int p = 1; p <= 4; ++p)
        {
            BSplineCurve c = random_curve(rng, p, std::size_t(p) + 5, rational);
            c.knots = {};
            c.knots.assign(std::size_t(p) + 1, 0.0);
            for (std::size_t i = 1; i <= 4; ++i)
                c.knots.push_back(double(i) / 5.0);
            c.knots.insert(c.knots.end(), std::size_t(p) + 1, 1.0);
            for (const double at : {0.13, 0.4, 0.77})
                for (int times = 1; times <= p - (at == 0.4 ? 1 : 0); ++times)
                {
                    const BSplineCurve r = insert_knot(c, at, times);
                    ASSERT_NO_THROW(validate(r));
                    EXPECT_EQ(r.control.size(), c.control.size() + std::size_t(times));
                    EXPECT_EQ(std::count(r.knots.begin(), r.knots.end(), at),
                              std::count(c.knots.begin(), c.knots.end(), at) + times);
                    for (int s = 0; s <= 50; ++s)
                        EXPECT_LT((evaluate(r, s / 50.0) - evaluate(c, s / 50.0)).norm(), 1e-12)
                            << "p " << p << " at " << at << " x" << times;
                }
            // Inserting past the degree, or outside the domain, is refused.
            EXPECT_THROW(insert_knot(c, 0.13, p + 1), InvalidInput);
            EXPECT_THROW(insert_knot(c, 1.5), InvalidInput);
        }
}

} // namespace
} // namespace colorsurf::fit
