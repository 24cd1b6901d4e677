// SPDX-License-Identifier: MIT
#include "colorsurf/fit/fit_curve.h"

#include "colorsurf/core/error.h"
#include "colorsurf/fit/basis.h"
#include "colorsurf/fit/evaluate.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace colorsurf::fit
{
namespace
{

std::string str(std::size_t n)
{
    return std::to_string(n);
}

// Cholesky factorization in place of the lower band of a symmetric matrix (half-bandwidth p,
// L(i, i - d) at i * (p + 1) + d); false when a pivot falls below `floor` times the largest
// diagonal entry (ill-conditioned: the solution would swing wildly between the data).
bool factor_band(std::vector<double>& band, std::size_t n, std::size_t p, double floor)
{
    const std::size_t w = p + 1;
    auto at = [&](std::size_t i, std::size_t j) -> double& { return band[i * w + (i - j)]; };
    double largest = 0.0;
    for (std::size_t j = 0; j < n; ++j)
        largest = std::max(largest, at(j, j));
    for (std::size_t j = 0; j < n; ++j)
    {
        double s = at(j, j);
        for (std::size_t k = j > p ? j - p : 0; k < j; ++k)
            s -= at(j, k) * at(j, k);
        if (!(s > floor * largest))
            return false;
        const double d = std::sqrt(s);
        at(j, j) = d;
        for (std::size_t i = j + 1; i < std::min(n, j + p + 1); ++i)
        {
            double t = at(i, j);
            for (std::size_t k = i > p ? i - p : 0; k < j; ++k)
                t -= at(i, k) * at(j, k);
            at(i, j) = t / d;
        }
    }
    return true;
}

[[noreturn]] void singular()
{
    throw InvalidInput("B-spline fit: the data does not determine the control points (a knot "
                       "span holds no data); use fewer control points or de Boor knots");
}

} // namespace

std::vector<double> parameterize(std::span<const Vec3d> points, Parameterization method)
{
    const std::size_t n = points.size();
    if (n < 2)
        throw InvalidInput("B-spline fit: needs at least 2 points, got " + str(n));
    for (std::size_t k = 0; k < n; ++k)
        if (!points[k].allFinite())
            throw InvalidInput("B-spline fit: point " + str(k) + " is not finite");
    std::vector<double> u(n, 0.0);
    for (std::size_t k = 1; k < n; ++k)
    {
        const double d = (points[k] - points[k - 1]).norm();
        if (!(d > 0.0))
            throw InvalidInput("B-spline fit: points " + str(k - 1) + " and " + str(k) +
                               " coincide (duplicate consecutive points have no parameter "
                               "between them; remove duplicates first)");
        double step = 1.0;
        if (method == Parameterization::Chord)
            step = d;
        else if (method == Parameterization::Centripetal)
            step = std::sqrt(d);
        u[k] = u[k - 1] + step;
    }
    const double total = u.back();
    for (double& x : u)
        x /= total;
    u.back() = 1.0;
    return u;
}

std::vector<double> knot_vector(std::span<const double> params, int degree, std::size_t count,
                                KnotPlacement placement)
{
    const std::size_t p = std::size_t(degree);
    const std::size_t n = count - 1;
    const std::size_t m = params.size() - 1;
    std::vector<double> knots(count + p + 1, 0.0);
    std::fill(knots.end() - std::ptrdiff_t(p + 1), knots.end(), 1.0);
    const std::size_t interior = n - p; // knots u_{p+1} .. u_n
    if (interior == 0)
        return knots;
    if (placement == KnotPlacement::Uniform)
    {
        for (std::size_t j = 1; j <= interior; ++j)
            knots[j + p] = double(j) / double(interior + 1);
    }
    else if (placement == KnotPlacement::Average)
    {
        // Averages of p consecutive parameters (4.8); with fewer control points than data, of
        // n + 1 parameters taken evenly among the data's.
        auto pick = [&](std::size_t i) {
            return params[n == m ? i
                                 : std::size_t(std::llround(double(i) * double(m) / double(n)))];
        };
        for (std::size_t j = 1; j <= interior; ++j)
        {
            double sum = 0.0;
            for (std::size_t i = j; i < j + p; ++i)
                sum += pick(i);
            knots[j + p] = sum / double(p);
        }
    }
    else
    {
        // u_{j+p} = (1 - α) ū_{i-1} + α ū_i, i = ⌊j d⌋, α = j d - i, d = (m + 1) / (n - p + 1).
        const double d = double(m + 1) / double(n - p + 1);
        for (std::size_t j = 1; j <= interior; ++j)
        {
            const double jd = double(j) * d;
            const std::size_t i = std::min(std::size_t(jd), m);
            const double alpha = jd - double(i);
            knots[j + p] = (1.0 - alpha) * params[i - 1] + alpha * params[i];
        }
    }
    return knots;
}

std::size_t control_count(const CurveFitParams& params, std::size_t points)
{
    const std::size_t need = std::size_t(params.degree) + 1;
    if (points < need)
        throw InvalidInput("B-spline fit: degree " + str(params.degree) + " needs at least " +
                           str(need) + " points, got " + str(points));
    if (params.control_count != 0)
    {
        if (params.control_count < need || params.control_count > points)
            throw InvalidInput("B-spline fit: --control-count must be in [" + str(need) + ", " +
                               str(points) + "] for " + str(points) + " points of degree " +
                               str(params.degree) + ", not " + str(params.control_count));
        return params.control_count;
    }
    if (!(params.control_points > 0.0 && params.control_points <= 100.0))
        throw InvalidInput("B-spline fit: --control-points must be in (0, 100], not " +
                           readable_number(params.control_points));
    const double wanted = std::round(params.control_points / 100.0 * double(points));
    return std::clamp(std::size_t(wanted), need, points);
}

FitSystem::FitSystem(std::span<const double> params, std::span<const double> knots, int degree)
    : count_(knots.size() - std::size_t(degree) - 1)
    , degree_(degree)
{
    const std::size_t p = std::size_t(degree);
    const std::size_t points = params.size();
    interpolate_ = count_ == points;
    first_.resize(points);
    basis_.resize(points * (p + 1));
    for (std::size_t k = 0; k < points; ++k)
    {
        const std::size_t span = find_span(knots, degree, count_, params[k]);
        first_[k] = span - p;
        basis_functions(knots, degree, span, params[k], std::span(&basis_[k * (p + 1)], p + 1));
    }
    if (interpolate_)
    {
        // Row k holds N_{first_k .. first_k + p}(ū_k): a band matrix, factored by Gaussian
        // elimination without pivoting (the collocation matrix is totally positive).
        for (std::size_t k = 0; k < points; ++k)
        {
            lower_ = std::max(lower_, k > first_[k] ? k - first_[k] : 0);
            upper_ = std::max(upper_, first_[k] + p > k ? first_[k] + p - k : 0);
        }
        const std::size_t w = lower_ + upper_ + 1;
        band_.assign(points * w, 0.0);
        auto a = [&](std::size_t i, std::size_t j) -> double&
        { return band_[i * w + j + lower_ - i]; };
        for (std::size_t k = 0; k < points; ++k)
            for (std::size_t j = 0; j <= p; ++j)
                a(k, first_[k] + j) = basis_[k * (p + 1) + j];
        for (std::size_t k = 0; k < points; ++k)
        {
            const double pivot = a(k, k);
            if (!(std::abs(pivot) > 1e-14))
                singular();
            for (std::size_t i = k + 1; i < std::min(points, k + lower_ + 1); ++i)
            {
                const double l = a(i, k) / pivot;
                a(i, k) = l;
                for (std::size_t j = k + 1; j < std::min(points, k + upper_ + 1); ++j)
                    a(i, j) -= l * a(k, j);
            }
        }
        return;
    }
    // Least squares over the interior control points 1 .. n-1 and the interior data 1 .. m-1:
    // NᵀN is symmetric with half-bandwidth p; its lower band, Cholesky-factored in place.
    const std::size_t unknowns = count_ - 2;
    const std::size_t w = p + 1;
    band_.assign(unknowns * w, 0.0); // L(i, i - d) at i * w + d
    auto at = [&](std::size_t i, std::size_t j) -> double& { return band_[i * w + (i - j)]; };
    for (std::size_t k = 1; k + 1 < points; ++k)
        for (std::size_t a = 0; a <= p; ++a)
        {
            const std::size_t i = first_[k] + a;
            if (i == 0 || i + 1 >= count_)
                continue;
            for (std::size_t b = 0; b <= a; ++b)
            {
                const std::size_t j = first_[k] + b;
                if (j == 0)
                    continue;
                at(i - 1, j - 1) += basis_[k * w + a] * basis_[k * w + b];
            }
        }
    // With control points near the data's count (over ~60 %, thesis Table 4.1) NᵀN turns
    // ill-conditioned even where every span holds data — the data sits at the supports' edges —
    // and the curve swings far off between the points (by 1e4 and more at 90 %). Then a small
    // first-difference penalty on the control points (λ Σ |P_i+1 − P_i|², the fixed ends
    // included: translation-invariant) steadies it: the least λ, from 1e-8 of NᵀN's largest
    // diagonal up by tens, that keeps every pivot above kFloor of it.
    constexpr double kFloor = 1e-2;
    const std::vector<double> normal = band_;
    double largest = 0.0;
    for (std::size_t j = 0; j < unknowns; ++j)
        largest = std::max(largest, at(j, j));
    for (double lambda = 0.0; !factor_band(band_, unknowns, p, kFloor);)
    {
        lambda = lambda == 0.0 ? 1e-8 * largest : lambda * 10.0;
        if (!(lambda <= 1e-1 * largest))
            singular();
        band_ = normal;
        for (std::size_t j = 0; j < unknowns; ++j)
        {
            at(j, j) += 2.0 * lambda;
            if (j > 0)
                at(j, j - 1) -= lambda;
        }
        penalty_ = lambda;
    }
}

void FitSystem::solve(std::span<const Vec3d> points, std::span<Vec3d> control) const
{
    const std::size_t p = std::size_t(degree_);
    const std::size_t m = points.size() - 1;
    if (interpolate_)
    {
        const std::size_t n = points.size();
        const std::size_t w = lower_ + upper_ + 1;
        auto a = [&](std::size_t i, std::size_t j) { return band_[i * w + j + lower_ - i]; };
        for (std::size_t i = 0; i < n; ++i) // L y = Q
        {
            Vec3d y = points[i];
            for (std::size_t j = i > lower_ ? i - lower_ : 0; j < i; ++j)
                y -= a(i, j) * control[j];
            control[i] = y;
        }
        for (std::size_t i = n; i-- > 0;) // U P = y
        {
            Vec3d x = control[i];
            for (std::size_t j = i + 1; j < std::min(n, i + upper_ + 1); ++j)
                x -= a(i, j) * control[j];
            control[i] = x / a(i, i);
        }
        return;
    }
    const std::size_t n = count_ - 1;
    const std::size_t unknowns = count_ - 2;
    const std::size_t w = p + 1;
    control[0] = points[0];
    control[n] = points[m];
    std::vector<Vec3d> rhs(unknowns, Vec3d::Zero());
    if (unknowns > 0) // the penalty's links to the fixed ends
    {
        rhs.front() += penalty_ * points[0];
        rhs.back() += penalty_ * points[m];
    }
    for (std::size_t k = 1; k < m; ++k)
    {
        // R_k = Q_k - N_0(ū_k) Q_0 - N_n(ū_k) Q_m, spread over the interior basis functions.
        Vec3d r = points[k];
        for (std::size_t a = 0; a <= p; ++a)
        {
            const std::size_t i = first_[k] + a;
            if (i == 0)
                r -= basis_[k * w + a] * points[0];
            else if (i == n)
                r -= basis_[k * w + a] * points[m];
        }
        for (std::size_t a = 0; a <= p; ++a)
        {
            const std::size_t i = first_[k] + a;
            if (i != 0 && i != n)
                rhs[i - 1] += basis_[k * w + a] * r;
        }
    }
    auto at = [&](std::size_t i, std::size_t j) { return band_[i * w + (i - j)]; };
    for (std::size_t i = 0; i < unknowns; ++i) // L y = R
    {
        Vec3d y = rhs[i];
        for (std::size_t k = i > p ? i - p : 0; k < i; ++k)
            y -= at(i, k) * rhs[k];
        rhs[i] = y / at(i, i);
    }
    for (std::size_t i = unknowns; i-- > 0;) // Lᵀ P = y
    {
        Vec3d x = rhs[i];
        for (std::size_t k = i + 1; k < std::min(unknowns, i + p + 1); ++k)
            x -= at(k, i) * rhs[k];
        rhs[i] = x / at(i, i);
    }
    for (std::size_t i = 0; i < unknowns; ++i)
        control[i + 1] = rhs[i];
}

FitError fit_error(const BSplineCurve& curve, std::span<const Vec3d> points,
                   std::span<const double> params)
{
    FitError e;
    const std::size_t m = points.size();
    double sum = 0.0;
    for (std::size_t k = 0; k < m; ++k)
    {
        const double d = (evaluate(curve, params[k]) - points[k]).norm();
        e.max = std::max(e.max, d);
        if (k > 0 && k + 1 < m)
            sum += d;
    }
    e.mean = m > 2 ? sum / double(m - 2) : 0.0;
    return e;
}

CurveFit fit_curve(std::span<const Vec3d> points, const CurveFitParams& params)
{
    if (params.degree < 1 || params.degree > std::uint32_t(kMaxDegree))
        throw InvalidInput("B-spline fit: --degree must be in [1, " + str(kMaxDegree) + "], not " +
                           str(params.degree));
    CurveFit out;
    out.resolved = params;
    const std::size_t count = control_count(params, points.size());
    out.resolved.control_count = std::uint32_t(count);
    out.params = parameterize(points, params.param);
    const int p = int(params.degree);
    const KnotPlacement placement = knot_placement(params.knots, count, points.size());
    out.resolved.knots = placement;
    out.curve.degree = p;
    out.curve.knots = knot_vector(out.params, p, count, placement);
    const FitSystem system(out.params, out.curve.knots, p);
    out.curve.control.resize(count);
    system.solve(points, out.curve.control);
    out.penalty = system.penalty();
    for (std::size_t i = 0; i < count; ++i)
        if (!out.curve.control[i].allFinite())
            singular();
    out.error = fit_error(out.curve, points, out.params);
    return out;
}

} // namespace colorsurf::fit
