// SPDX-License-Identifier: MIT
// B-spline / NURBS curves and surfaces as plain data (SPEC §6): what fitting makes and CAD
// writers (IGES, DXF) take. The algorithms on them live in fit/.
#pragma once

#include "colorsurf/core/types.h"

#include <cstddef>
#include <optional>
#include <vector>

namespace colorsurf
{

/// A B-spline curve of degree p over knots u_0 <= ... <= u_m, m = n + p + 1 for the n + 1
/// control points; rational (NURBS) when weights are given, one positive weight per control
/// point. Control points are world coordinates (no ScanCloud origin).
struct BSplineCurve
{
    int degree = 3;
    std::vector<double> knots;
    std::vector<Vec3d> control;
    std::vector<double> weights; ///< empty = non-rational (every weight 1)
    std::optional<Rgb8> color;   ///< of the whole curve, when it has one

    bool rational() const { return !weights.empty(); }
};

/// A tensor-product B-spline surface: count_u × count_v control points, row-major
/// (control[i * count_v + j] is P_ij, i along u), knots_u.size() == count_u + degree_u + 1
/// and likewise for v; rational when weights (same layout) are given.
struct BSplineSurface
{
    int degree_u = 3;
    int degree_v = 3;
    std::vector<double> knots_u;
    std::vector<double> knots_v;
    std::size_t count_u = 0;
    std::size_t count_v = 0;
    std::vector<Vec3d> control;
    std::vector<double> weights; ///< empty = non-rational
    std::optional<Rgb8> color;

    bool rational() const { return !weights.empty(); }
    const Vec3d& at(std::size_t i, std::size_t j) const { return control[i * count_v + j]; }
};

/// Checks degree >= 1, at least degree + 1 control points, the knot count, non-decreasing
/// finite knots with a non-empty domain, finite control points and positive finite weights.
/// \throws InvalidInput naming the first broken invariant.
void validate(const BSplineCurve& curve);
/// As for curves, in both directions, and control.size() == count_u * count_v.
void validate(const BSplineSurface& surface);

} // namespace colorsurf
