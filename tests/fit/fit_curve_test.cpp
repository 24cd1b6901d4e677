// SPDX-License-Identifier: MIT
// Curve fitting (SPEC §6, thesis 4.1): what each part promises — polynomials reproduced,
// interpolation through every point, error falling as control points grow (Table 4.1),
// centripetal parameters following sharp turns, de Boor knots with data in every span — and
// clear errors for data that cannot be fitted.
#include "colorsurf/core/error.h"
#include "colorsurf/fit/evaluate.h"
#include "colorsurf/fit/fit_curve.h"

#include <cmath>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace colorsurf::fit
{
namespace
{

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// A scan-line-like profile: a few bumps, sampled unevenly, with a little noise.
std::vector<Vec3d> profile(std::size_t n, double noise, unsigned seed = 1)
{
    std::mt19937 rng(seed);
    std::normal_distribution<double> gauss(0.0, noise > 0.0 ? noise : 1.0);
    std::uniform_real_distribution<double> jitter(-0.3, 0.3);
    std::vector<Vec3d> out;
    for (std::size_t k = 0; k < n; ++k)
    {
        const double x = (double(k) + (k > 0 && k + 1 < n ? jitter(rng) : 0.0)) / double(n - 1);
        const double y = 0.2 * std::sin(6.0 * x) + 0.05 * std::sin(23.0 * x) + x * x;
        out.emplace_back(10.0 * x, 10.0 * y + (noise > 0.0 ? gauss(rng) : 0.0), 2.0);
    }
    return out;
}

TEST(FitCurve, APolynomialOfTheDegreeIsRecoveredExactlyAtAnyControlCount)
{
    // x = t, y = t^2, z = t^3 - t at uniform t: uniform parameters are t itself, and B-splines
    // of degree 3 reproduce cubics whatever the knots.
    std::vector<Vec3d> points;
    const std::size_t n = 101;
    for (std::size_t k = 0; k < n; ++k)
    {
        const double t = double(k) / double(n - 1);
        points.emplace_back(t, t * t, t * t * t - t);
    }
    for (const double cpn : {5.0, 30.0, 60.0, 100.0})
        for (const KnotPlacement knots :
             {KnotPlacement::DeBoor, KnotPlacement::Average, KnotPlacement::Uniform})
        {
            const CurveFit fit = fit_curve(
                points,
                {.control_points = cpn, .param = Parameterization::Uniform, .knots = knots});
            EXPECT_LT(fit.error.max, 1e-12) << cpn;
            ASSERT_NO_THROW(validate(fit.curve));
            // Between the data too. Uniform knots under an interpolation are ill-conditioned
            // (P&T 9.2.1 advise against them): there rounding reaches ~1e-10.
            const double tolerance = cpn == 100.0 && knots == KnotPlacement::Uniform ? 1e-9 : 1e-13;
            for (int s = 0; s <= 333; ++s)
            {
                const double t = s / 333.0;
                EXPECT_LT((evaluate(fit.curve, t) - Vec3d(t, t * t, t * t * t - t)).norm(),
                          tolerance);
            }
        }
}

TEST(FitCurve, OnItsOwnParametersAndKnotsTheSystemRecoversACurvesControlPoints)
{
    // Data sampled from a B-spline at known parameters: the fit on those parameters and knots
    // returns the same control points, by interpolation and by least squares.
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> coord(-5.0, 5.0);
    BSplineCurve truth;
    truth.degree = 3;
    truth.knots = {0, 0, 0, 0, 0.15, 0.3, 0.5, 0.7, 0.85, 1, 1, 1, 1};
    for (int i = 0; i < 9; ++i)
        truth.control.emplace_back(coord(rng), coord(rng), coord(rng));
    for (const std::size_t m : {9u, 40u, 400u})
    {
        std::vector<double> params(m);
        std::vector<Vec3d> points(m);
        for (std::size_t k = 0; k < m; ++k)
        {
            params[k] = double(k) / double(m - 1);
            points[k] = evaluate(truth, params[k]);
        }
        if (m == 9) // interpolation needs Schoenberg–Whitney: averaged parameters for these knots
            for (std::size_t k = 0; k < m; ++k)
            {
                double a = 0.0;
                for (std::size_t j = k + 1; j <= k + 3; ++j)
                    a += truth.knots[j];
                params[k] = a / 3.0;
                points[k] = evaluate(truth, params[k]);
            }
        const FitSystem system(params, truth.knots, 3);
        std::vector<Vec3d> control(system.count());
        system.solve(points, control);
        ASSERT_EQ(control.size(), truth.control.size());
        for (std::size_t i = 0; i < control.size(); ++i)
            EXPECT_LT((control[i] - truth.control[i]).norm(), 1e-9) << "m " << m << " i " << i;
    }
}

TEST(FitCurve, InterpolationPassesEveryPoint)
{
    const std::vector<Vec3d> points = profile(300, 0.05);
    for (const Parameterization param :
         {Parameterization::Uniform, Parameterization::Chord, Parameterization::Centripetal})
        for (const std::uint32_t degree : {1u, 2u, 3u, 5u})
        {
            const CurveFit fit =
                fit_curve(points, {.degree = degree, .control_points = 100.0, .param = param});
            EXPECT_EQ(fit.curve.control.size(), points.size());
            EXPECT_LT(fit.error.max, 1e-9) << to_word(param) << " p " << degree;
            EXPECT_EQ(fit.resolved.knots, KnotPlacement::Average);
        }
}

TEST(FitCurve, MoreControlPointsFitCloserAsTable41Says)
{
    // Thesis Table 4.1 on a 50-point line, CPN 20..70 %: the mean error falls at every step.
    const std::vector<Vec3d> points = profile(50, 0.0);
    double previous = std::numeric_limits<double>::infinity();
    for (const double cpn : {20.0, 30.0, 40.0, 50.0, 60.0, 70.0})
    {
        const CurveFit fit = fit_curve(points, {.control_points = cpn});
        EXPECT_EQ(fit.resolved.control_count, std::uint32_t(std::round(cpn / 2.0)));
        EXPECT_LT(fit.error.mean, previous) << cpn;
        EXPECT_LE(fit.error.mean, fit.error.max);
        previous = fit.error.mean;
    }
    // And on a long noisy line (2,000 points), from 5 to 60 %.
    const std::vector<Vec3d> line = profile(2000, 0.002);
    previous = std::numeric_limits<double>::infinity();
    for (const double cpn : {0.5, 1.0, 2.0, 5.0, 30.0, 60.0})
    {
        const CurveFit fit = fit_curve(line, {.control_points = cpn});
        EXPECT_LT(fit.error.mean, previous) << cpn;
        previous = fit.error.mean;
    }
    // Past the noise the fit follows it: at 30 % the mean error is about the noise, not less
    // than half of it.
    EXPECT_GT(previous, 0.5 * 0.002 * 0.5);
}

TEST(FitCurve, NearInterpolationStaysOnTheData)
{
    // Over ~60 % control points the end-constrained normal equations turn ill-conditioned (the
    // data sits at the supports' edges; at 90 % the plain solution swung 1e4-1e6 off the data
    // between the points): the fit must come out close to the data and without swinging.
    for (const std::size_t m : {50u, 400u, 2000u})
        for (const double cpn : {80.0, 90.0, 95.0, 99.0})
        {
            const std::vector<Vec3d> points = profile(m, 0.01, unsigned(m));
            const CurveFit fit = fit_curve(points, {.control_points = cpn});
            EXPECT_LT(fit.error.max, 0.1) << m << " " << cpn;
            double swing = 0.0;
            for (std::size_t k = 0; k + 1 < m; ++k)
                for (int s = 1; s < 4; ++s)
                {
                    const double u = fit.params[k] + (fit.params[k + 1] - fit.params[k]) * s / 4;
                    const Vec3d a = points[k], ab = points[k + 1] - points[k];
                    const Vec3d p = evaluate(fit.curve, u);
                    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
                    swing = std::max(swing, (p - (a + t * ab)).norm());
                }
            EXPECT_LT(swing, 0.2) << m << " " << cpn;
        }
}

TEST(FitCurve, CentripetalFollowsSharpTurnsBetterThanUniform)
{
    // A zigzag of long legs and short steps (Lee 1989): interpolated with uniform or chord
    // parameters the curve swings far off the data polygon at the turns.
    const std::vector<Vec3d> points = {{0, 0, 0},   {5, 0, 0}, {5, 0.3, 0},
                                       {0, 0.3, 0}, {0, 5, 0}, {0.3, 5, 0}};
    auto swing = [&](Parameterization param)
    {
        const CurveFit fit = fit_curve(points, {.control_points = 100.0, .param = param});
        double worst = 0.0;
        for (int s = 0; s <= 4000; ++s)
        {
            const Vec3d p = evaluate(fit.curve, s / 4000.0);
            double nearest = std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i + 1 < points.size(); ++i)
            {
                const Vec3d ab = points[i + 1] - points[i];
                const double t = std::clamp((p - points[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
                nearest = std::min(nearest, (p - (points[i] + t * ab)).norm());
            }
            worst = std::max(worst, nearest);
        }
        return worst;
    };
    const double uniform = swing(Parameterization::Uniform);
    const double chord = swing(Parameterization::Chord);
    const double centripetal = swing(Parameterization::Centripetal);
    EXPECT_LT(centripetal, 0.6 * uniform) << centripetal << " vs " << uniform;
    EXPECT_LT(centripetal, 0.6 * chord) << centripetal << " vs " << chord;
}

TEST(FitCurve, DeBoorKnotsLeaveNoSpanWithoutData)
{
    std::mt19937 rng(4);
    for (int trial = 0; trial < 200; ++trial)
    {
        const std::size_t m = 8 + std::size_t(rng() % 300);
        const std::uint32_t p = 1 + std::uint32_t(rng() % 5);
        const std::vector<Vec3d> points = profile(m, 0.01, unsigned(trial));
        const std::vector<double> params = parameterize(points, Parameterization::Centripetal);
        const std::size_t count = p + 1 + std::size_t(rng() % (m - p - 1));
        const std::vector<double> knots = knot_vector(params, int(p), count, KnotPlacement::DeBoor);
        ASSERT_EQ(knots.size(), count + p + 1);
        for (std::size_t i = p; i < count; ++i)
        {
            ASSERT_LT(knots[i], knots[i + 1])
                << "empty span " << i << ", m " << m << " n " << count;
            const auto inside =
                std::count_if(params.begin(), params.end(),
                              [&](double u) { return u >= knots[i] && u <= knots[i + 1]; });
            EXPECT_GE(inside, 1);
        }
    }
}

TEST(FitCurve, BadDataAndParametersAreClearErrorsNeverNaN)
{
    const std::vector<Vec3d> three = {{0, 0, 0}, {1, 0, 0}, {2, 1, 0}};
    EXPECT_THAT([&] { fit_curve(three, {.degree = 3}); },
                ThrowsMessage<InvalidInput>(HasSubstr("degree 3 needs at least 4 points, got 3")));
    std::vector<Vec3d> dup = profile(20, 0.0);
    dup[7] = dup[6];
    EXPECT_THAT([&] { fit_curve(dup); },
                ThrowsMessage<InvalidInput>(HasSubstr("points 6 and 7 coincide")));
    std::vector<Vec3d> nan = profile(20, 0.0);
    nan[3].y() = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THAT([&] { fit_curve(nan); },
                ThrowsMessage<InvalidInput>(HasSubstr("point 3 is not finite")));
    const std::vector<Vec3d> ok = profile(20, 0.0);
    EXPECT_THAT([&] { fit_curve(ok, {.control_points = 0.0}); },
                ThrowsMessage<InvalidInput>(HasSubstr("--control-points must be in (0, 100]")));
    EXPECT_THAT([&] { fit_curve(ok, {.control_points = 150.0}); },
                ThrowsMessage<InvalidInput>(HasSubstr("--control-points")));
    EXPECT_THAT([&] { fit_curve(ok, {.control_count = 21}); },
                ThrowsMessage<InvalidInput>(HasSubstr("--control-count must be in [4, 20]")));
    EXPECT_THAT([&] { fit_curve(ok, {.control_count = 3}); },
                ThrowsMessage<InvalidInput>(HasSubstr("--control-count")));
    // Uniform knots over data clustered at one end leave spans empty: the penalty bridges
    // them (no NaN, the data still fitted), and the fit says it was needed.
    std::vector<Vec3d> clustered;
    for (int k = 0; k < 30; ++k)
        clustered.emplace_back(k < 28 ? 0.001 * k : 100.0 * (k - 27), 0.01 * (k % 3), 0);
    const CurveFit bridged =
        fit_curve(clustered, {.control_count = 12, .knots = KnotPlacement::Uniform});
    EXPECT_GT(bridged.penalty, 0.0);
    for (const Vec3d& p : bridged.curve.control)
        EXPECT_TRUE(p.allFinite());
    EXPECT_LT(bridged.error.max, 1.0); // 0.5 % of the curve's 200 length
    // Where the system is well posed there is no penalty (the exact recoveries above).
    EXPECT_EQ(fit_curve(profile(400, 0.01), {.control_points = 30.0}).penalty, 0.0);
    // The smallest fits work: two points of degree 1, degree + 1 points.
    const CurveFit line = fit_curve(std::vector<Vec3d>{{0, 0, 0}, {3, 4, 0}}, {.degree = 1});
    EXPECT_LT((evaluate(line.curve, 0.5) - Vec3d(1.5, 2, 0)).norm(), 1e-15);
    const CurveFit four = fit_curve(std::vector<Vec3d>(ok.begin(), ok.begin() + 4));
    EXPECT_LT(four.error.max, 1e-9);
}

} // namespace
} // namespace colorsurf::fit
