// SPDX-License-Identifier: MIT
// Evaluating B-spline and NURBS curves and surfaces (SPEC §6, thesis 4.17; The NURBS Book
// A3.1–A4.4): points, derivatives, normals, and knot insertion (A5.1).
#pragma once

#include "colorsurf/core/bspline.h"
#include "colorsurf/core/types.h"

#include <span>
#include <utility>

namespace colorsurf::fit
{

/// The parameter interval [u_p, u_{n+1}] a curve is defined on.
std::pair<double, double> domain(const BSplineCurve& curve);
/// The u and v intervals of a surface.
std::pair<double, double> domain_u(const BSplineSurface& surface);
std::pair<double, double> domain_v(const BSplineSurface& surface);

/// C(u), rational when the curve has weights; u is clamped to the domain.
Vec3d evaluate(const BSplineCurve& curve, double u);

/// C(u) and its derivatives: out[k] = C^(k)(u) for k = 0 .. out.size() - 1 (rational curves by
/// the quotient rule on the homogeneous curve, A4.2).
void derivatives(const BSplineCurve& curve, double u, std::span<Vec3d> out);

/// S(u, v), rational when the surface has weights; u and v are clamped to the domain.
Vec3d evaluate(const BSplineSurface& surface, double u, double v);

/// A point of a surface with its first partial derivatives.
struct SurfacePoint
{
    Vec3d point;
    Vec3d du; ///< ∂S/∂u
    Vec3d dv; ///< ∂S/∂v
    /// The unit normal du × dv; zero where the surface is degenerate (du ∥ dv).
    Vec3d normal() const;
};
SurfacePoint evaluate_with_derivatives(const BSplineSurface& surface, double u, double v);

/// The same curve with the knot u inserted `times` times (Boehm's algorithm, A5.1, on the
/// homogeneous control points): the shape does not change. u must be inside the domain and its
/// multiplicity stay at most the degree. \throws InvalidInput otherwise.
BSplineCurve insert_knot(const BSplineCurve& curve, double u, int times = 1);

} // namespace colorsurf::fit
