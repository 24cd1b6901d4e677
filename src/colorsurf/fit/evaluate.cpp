// SPDX-License-Identifier: MIT
#include "colorsurf/fit/evaluate.h"

#include "colorsurf/core/error.h"
#include "colorsurf/fit/basis.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <string>

namespace colorsurf::fit
{
namespace
{

constexpr std::size_t kW = kMaxDegree + 1;

double clamp_to(double u, std::pair<double, double> range)
{
    return std::clamp(u, range.first, range.second);
}

double weight_of(const std::vector<double>& weights, std::size_t i)
{
    return weights.empty() ? 1.0 : weights[i];
}

} // namespace

std::pair<double, double> domain(const BSplineCurve& c)
{
    return {c.knots[std::size_t(c.degree)], c.knots[c.control.size()]};
}

std::pair<double, double> domain_u(const BSplineSurface& s)
{
    return {s.knots_u[std::size_t(s.degree_u)], s.knots_u[s.count_u]};
}

std::pair<double, double> domain_v(const BSplineSurface& s)
{
    return {s.knots_v[std::size_t(s.degree_v)], s.knots_v[s.count_v]};
}

Vec3d evaluate(const BSplineCurve& c, double u)
{
    u = clamp_to(u, domain(c));
    const std::size_t p = std::size_t(c.degree);
    const std::size_t span = find_span(c.knots, c.degree, c.control.size(), u);
    std::array<double, kW> n{};
    basis_functions(c.knots, c.degree, span, u, std::span(n.data(), p + 1));
    Vec3d sum = Vec3d::Zero();
    double w = 0.0;
    for (std::size_t j = 0; j <= p; ++j)
    {
        const std::size_t i = span - p + j;
        const double nw = n[j] * weight_of(c.weights, i);
        sum += nw * c.control[i];
        w += nw;
    }
    return sum / w;
}

void derivatives(const BSplineCurve& c, double u, std::span<Vec3d> out)
{
    if (out.empty())
        return;
    u = clamp_to(u, domain(c));
    const std::size_t p = std::size_t(c.degree);
    const std::size_t order = out.size() - 1;
    const std::size_t span = find_span(c.knots, c.degree, c.control.size(), u);
    std::vector<double> ders((order + 1) * (p + 1));
    basis_derivatives(c.knots, c.degree, span, u, int(order), ders);
    // The homogeneous curve's derivatives A^(k) (weighted points) and w^(k).
    std::vector<Vec3d> a(order + 1, Vec3d::Zero());
    std::vector<double> w(order + 1, 0.0);
    for (std::size_t k = 0; k <= order; ++k)
        for (std::size_t j = 0; j <= p; ++j)
        {
            const std::size_t i = span - p + j;
            const double nw = ders[k * (p + 1) + j] * weight_of(c.weights, i);
            a[k] += nw * c.control[i];
            w[k] += nw;
        }
    // C^(k) = (A^(k) - sum_{i=1..k} binom(k, i) w^(i) C^(k-i)) / w (A4.2).
    for (std::size_t k = 0; k <= order; ++k)
    {
        Vec3d v = a[k];
        double binom = 1.0;
        for (std::size_t i = 1; i <= k; ++i)
        {
            binom = binom * double(k - i + 1) / double(i);
            v -= binom * w[i] * out[k - i];
        }
        out[k] = v / w[0];
    }
}

Vec3d evaluate(const BSplineSurface& s, double u, double v)
{
    u = clamp_to(u, domain_u(s));
    v = clamp_to(v, domain_v(s));
    const std::size_t p = std::size_t(s.degree_u);
    const std::size_t q = std::size_t(s.degree_v);
    const std::size_t su = find_span(s.knots_u, s.degree_u, s.count_u, u);
    const std::size_t sv = find_span(s.knots_v, s.degree_v, s.count_v, v);
    std::array<double, kW> nu{};
    std::array<double, kW> nv{};
    basis_functions(s.knots_u, s.degree_u, su, u, std::span(nu.data(), p + 1));
    basis_functions(s.knots_v, s.degree_v, sv, v, std::span(nv.data(), q + 1));
    Vec3d a = Vec3d::Zero();
    double w = 0.0;
    for (std::size_t k = 0; k <= p; ++k)
        for (std::size_t l = 0; l <= q; ++l)
        {
            const std::size_t index = (su - p + k) * s.count_v + (sv - q + l);
            const double n = nu[k] * nv[l] * weight_of(s.weights, index);
            a += n * s.control[index];
            w += n;
        }
    return a / w;
}

Vec3d SurfacePoint::normal() const
{
    const Vec3d n = du.cross(dv);
    const double length = n.norm();
    return length > 0.0 ? Vec3d(n / length) : Vec3d::Zero();
}

SurfacePoint evaluate_with_derivatives(const BSplineSurface& s, double u, double v)
{
    u = clamp_to(u, domain_u(s));
    v = clamp_to(v, domain_v(s));
    const std::size_t p = std::size_t(s.degree_u);
    const std::size_t q = std::size_t(s.degree_v);
    const std::size_t su = find_span(s.knots_u, s.degree_u, s.count_u, u);
    const std::size_t sv = find_span(s.knots_v, s.degree_v, s.count_v, v);
    std::array<double, 2 * kW> nu{};
    std::array<double, 2 * kW> nv{};
    basis_derivatives(s.knots_u, s.degree_u, su, u, 1, std::span(nu.data(), 2 * (p + 1)));
    basis_derivatives(s.knots_v, s.degree_v, sv, v, 1, std::span(nv.data(), 2 * (q + 1)));
    Vec3d a = Vec3d::Zero(), au = Vec3d::Zero(), av = Vec3d::Zero();
    double w = 0.0, wu = 0.0, wv = 0.0;
    for (std::size_t k = 0; k <= p; ++k)
    {
        const std::size_t i = su - p + k;
        for (std::size_t l = 0; l <= q; ++l)
        {
            const std::size_t j = sv - q + l;
            const std::size_t index = i * s.count_v + j;
            const double weight = weight_of(s.weights, index);
            const Vec3d pw = weight * s.control[index];
            const double n00 = nu[k] * nv[l];
            const double n10 = nu[p + 1 + k] * nv[l];
            const double n01 = nu[k] * nv[q + 1 + l];
            a += n00 * pw;
            au += n10 * pw;
            av += n01 * pw;
            w += n00 * weight;
            wu += n10 * weight;
            wv += n01 * weight;
        }
    }
    SurfacePoint out;
    out.point = a / w;
    out.du = (au - wu * out.point) / w;
    out.dv = (av - wv * out.point) / w;
    return out;
}

BSplineCurve insert_knot(const BSplineCurve& c, double u, int times)
{
    validate(c);
    const auto [lo, hi] = domain(c);
    if (!(u > lo && u < hi))
        throw InvalidInput("knot insertion: u = " + readable_number(u) +
                           " is not inside the domain (" + readable_number(lo) + ", " +
                           readable_number(hi) + ")");
    const int p = c.degree;
    const std::size_t np = c.control.size() - 1;
    const std::size_t k = find_span(c.knots, p, c.control.size(), u);
    const int s = int(std::count(c.knots.begin(), c.knots.end(), u));
    if (times < 1 || times + s > p)
        throw InvalidInput("knot insertion: inserting " + readable_number(times) + " times at " +
                           readable_number(u) + " (multiplicity " + readable_number(s) +
                           ") would pass the degree " + readable_number(p));
    const std::size_t r = std::size_t(times);
    // Homogeneous control points (x w, y w, z w, w).
    std::vector<Vec4d> pw(np + 1);
    for (std::size_t i = 0; i <= np; ++i)
    {
        const double w = weight_of(c.weights, i);
        pw[i] << w * c.control[i], w;
    }
    BSplineCurve out;
    out.degree = p;
    out.color = c.color;
    out.knots.reserve(c.knots.size() + r);
    out.knots.insert(out.knots.end(), c.knots.begin(), c.knots.begin() + std::ptrdiff_t(k + 1));
    out.knots.insert(out.knots.end(), r, u);
    out.knots.insert(out.knots.end(), c.knots.begin() + std::ptrdiff_t(k + 1), c.knots.end());
    std::vector<Vec4d> q(np + 1 + r);
    const std::size_t pp = std::size_t(p);
    const std::size_t ss = std::size_t(s);
    for (std::size_t i = 0; i + pp <= k; ++i)
        q[i] = pw[i];
    for (std::size_t i = k - ss; i <= np; ++i)
        q[i + r] = pw[i];
    std::vector<Vec4d> rw(pp + 1);
    for (std::size_t i = 0; i + ss <= pp; ++i)
        rw[i] = pw[k - pp + i];
    std::size_t l = 0;
    for (std::size_t j = 1; j <= r; ++j)
    {
        l = k - pp + j;
        for (std::size_t i = 0; i + j + ss <= pp; ++i)
        {
            const double alpha = (u - c.knots[l + i]) / (c.knots[i + k + 1] - c.knots[l + i]);
            rw[i] = alpha * rw[i + 1] + (1.0 - alpha) * rw[i];
        }
        q[l] = rw[0];
        q[k + r - j - ss] = rw[pp - j - ss];
    }
    for (std::size_t i = l + 1; i < k - ss; ++i)
        q[i] = rw[i - l];
    out.control.resize(q.size());
    if (c.rational())
        out.weights.resize(q.size());
    for (std::size_t i = 0; i < q.size(); ++i)
    {
        out.control[i] = q[i].head<3>() / q[i][3];
        if (c.rational())
            out.weights[i] = q[i][3];
    }
    return out;
}

} // namespace colorsurf::fit
