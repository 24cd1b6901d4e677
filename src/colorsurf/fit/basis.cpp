// SPDX-License-Identifier: MIT
#include "colorsurf/fit/basis.h"

#include <algorithm>
#include <array>
#include <cassert>

namespace colorsurf::fit
{

std::size_t find_span(std::span<const double> knots, int degree, std::size_t count, double u)
{
    const std::size_t p = std::size_t(degree);
    const std::size_t n = count - 1;
    assert(knots.size() == count + p + 1);
    if (!(u < knots[n + 1])) // also NaN: the last span rather than an index out of range
    {
        // The last non-empty span: u_i < u_{i+1} = u_{n+1}.
        std::size_t i = n;
        while (i > p && !(knots[i] < knots[n + 1]))
            --i;
        return i;
    }
    if (u <= knots[p])
    {
        std::size_t i = p;
        while (i < n && !(knots[i] < knots[i + 1]))
            ++i;
        return i;
    }
    // The last i in [p, n] with knots[i] <= u: upper_bound over u_{p+1..n}.
    const auto first = knots.begin() + std::ptrdiff_t(p + 1);
    const auto last = knots.begin() + std::ptrdiff_t(n + 1);
    return std::size_t(std::upper_bound(first, last, u) - knots.begin()) - 1;
}

void basis_functions(std::span<const double> knots, int degree, std::size_t span, double u,
                     std::span<double> out)
{
    const int p = degree;
    assert(p >= 0 && p <= kMaxDegree && out.size() == std::size_t(p) + 1);
    std::array<double, kMaxDegree + 1> left{};
    std::array<double, kMaxDegree + 1> right{};
    out[0] = 1.0;
    for (int j = 1; j <= p; ++j)
    {
        left[std::size_t(j)] = u - knots[span + 1 - std::size_t(j)];
        right[std::size_t(j)] = knots[span + std::size_t(j)] - u;
        double saved = 0.0;
        for (int r = 0; r < j; ++r)
        {
            const double denominator = right[std::size_t(r + 1)] + left[std::size_t(j - r)];
            const double temp = out[std::size_t(r)] / denominator;
            out[std::size_t(r)] = saved + right[std::size_t(r + 1)] * temp;
            saved = left[std::size_t(j - r)] * temp;
        }
        out[std::size_t(j)] = saved;
    }
}

void basis_derivatives(std::span<const double> knots, int degree, std::size_t span, double u,
                       int order, std::span<double> out)
{
    const int p = degree;
    const std::size_t w = std::size_t(p) + 1; // row width of out and of the tables
    assert(p >= 0 && p <= kMaxDegree && order >= 0 && out.size() == std::size_t(order + 1) * w);
    constexpr std::size_t kW = kMaxDegree + 1;
    // ndu: the basis functions of every degree (upper triangle, with the knot differences in
    // the lower one), as A2.3 tabulates them.
    std::array<double, kW * kW> ndu{};
    std::array<double, kW> left{};
    std::array<double, kW> right{};
    auto at = [](std::size_t r, std::size_t c) { return r * kW + c; };
    ndu[at(0, 0)] = 1.0;
    for (std::size_t j = 1; j <= std::size_t(p); ++j)
    {
        left[j] = u - knots[span + 1 - j];
        right[j] = knots[span + j] - u;
        double saved = 0.0;
        for (std::size_t r = 0; r < j; ++r)
        {
            ndu[at(j, r)] = right[r + 1] + left[j - r];
            const double temp = ndu[at(r, j - 1)] / ndu[at(j, r)];
            ndu[at(r, j)] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[at(j, j)] = saved;
    }
    std::fill(out.begin(), out.end(), 0.0);
    for (std::size_t j = 0; j < w; ++j)
        out[j] = ndu[at(j, std::size_t(p))];
    const int top = std::min(order, p);
    std::array<double, 2 * kW> a{}; // two rows of the coefficients, swapped each step
    for (int r = 0; r <= p; ++r)
    {
        std::size_t s1 = 0;
        std::size_t s2 = kW;
        a[0] = 1.0;
        for (int k = 1; k <= top; ++k)
        {
            double d = 0.0;
            const int rk = r - k;
            const int pk = p - k;
            if (r >= k)
            {
                a[s2] = a[s1] / ndu[at(std::size_t(pk + 1), std::size_t(rk))];
                d = a[s2] * ndu[at(std::size_t(rk), std::size_t(pk))];
            }
            const int j1 = rk >= -1 ? 1 : -rk;
            const int j2 = r - 1 <= pk ? k - 1 : p - r;
            for (int j = j1; j <= j2; ++j)
            {
                a[s2 + std::size_t(j)] = (a[s1 + std::size_t(j)] - a[s1 + std::size_t(j - 1)]) /
                                         ndu[at(std::size_t(pk + 1), std::size_t(rk + j))];
                d += a[s2 + std::size_t(j)] * ndu[at(std::size_t(rk + j), std::size_t(pk))];
            }
            if (r <= pk)
            {
                a[s2 + std::size_t(k)] =
                    -a[s1 + std::size_t(k - 1)] / ndu[at(std::size_t(pk + 1), std::size_t(r))];
                d += a[s2 + std::size_t(k)] * ndu[at(std::size_t(r), std::size_t(pk))];
            }
            out[std::size_t(k) * w + std::size_t(r)] = d;
            std::swap(s1, s2);
        }
    }
    double factor = p;
    for (int k = 1; k <= top; ++k)
    {
        for (std::size_t j = 0; j < w; ++j)
            out[std::size_t(k) * w + j] *= factor;
        factor *= p - k;
    }
}

} // namespace colorsurf::fit
