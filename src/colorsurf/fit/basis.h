// SPDX-License-Identifier: MIT
// B-spline basis functions (SPEC §6, thesis 4.1; The NURBS Book A2.1–A2.3): the span of a
// parameter, the p + 1 non-zero basis functions there and their derivatives — without the
// recursion of Cox–de Boor, and without allocating.
#pragma once

#include <cstddef>
#include <span>

namespace colorsurf::fit
{

/// The highest degree fit/ evaluates (its work arrays live on the stack).
inline constexpr int kMaxDegree = 15;

/// The knot span i (p <= i <= n) with u_i <= u < u_{i+1} over the domain [u_p, u_{n+1}] of
/// `count` = n + 1 control points; u at or past the domain's end gives the last non-empty span,
/// u before its start the first (A2.1, by binary search).
std::size_t find_span(std::span<const double> knots, int degree, std::size_t count, double u);

/// The p + 1 basis functions N_{span-p..span, p}(u) that can be non-zero at u, into `out`
/// (size p + 1); they are non-negative and sum to 1 (A2.2).
void basis_functions(std::span<const double> knots, int degree, std::size_t span, double u,
                     std::span<double> out);

/// The basis functions and their derivatives up to `order` at u: out[k * (p + 1) + j] is the
/// k-th derivative of N_{span-p+j, p} (A2.3); derivatives above the degree are 0. `out` has
/// (order + 1) * (p + 1) entries.
void basis_derivatives(std::span<const double> knots, int degree, std::size_t span, double u,
                       int order, std::span<double> out);

} // namespace colorsurf::fit
