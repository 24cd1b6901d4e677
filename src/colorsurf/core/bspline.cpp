// SPDX-License-Identifier: MIT
#include "colorsurf/core/bspline.h"

#include "colorsurf/core/error.h"

#include <cmath>
#include <string>

namespace colorsurf
{
namespace
{

// The checks one direction of a curve or surface needs.
void check_direction(int degree, std::size_t count, const std::vector<double>& knots,
                     const char* what)
{
    auto fail = [what](const std::string& message)
    { throw InvalidInput(std::string(what) + ": " + message); };
    if (degree < 1)
        fail("degree must be at least 1, got " + std::to_string(degree));
    if (count < std::size_t(degree) + 1)
        fail("degree " + std::to_string(degree) + " needs at least " + std::to_string(degree + 1) +
             " control points, got " + std::to_string(count));
    if (knots.size() != count + std::size_t(degree) + 1)
        fail(std::to_string(count) + " control points of degree " + std::to_string(degree) +
             " need " + std::to_string(count + std::size_t(degree) + 1) + " knots, got " +
             std::to_string(knots.size()));
    for (std::size_t i = 0; i < knots.size(); ++i)
    {
        if (!std::isfinite(knots[i]))
            fail("knot " + std::to_string(i) + " is not finite");
        if (i > 0 && knots[i] < knots[i - 1])
            fail("knot " + std::to_string(i) + " (" + readable_number(knots[i]) +
                 ") is less than the one before (" + readable_number(knots[i - 1]) + ")");
    }
    if (!(knots[std::size_t(degree)] < knots[count]))
        fail("the knots leave an empty domain [u_p, u_n+1]");
}

void check_points(const std::vector<Vec3d>& control, const std::vector<double>& weights,
                  const char* what)
{
    for (std::size_t i = 0; i < control.size(); ++i)
        if (!control[i].allFinite())
            throw InvalidInput(std::string(what) + ": control point " + std::to_string(i) +
                               " is not finite");
    if (!weights.empty() && weights.size() != control.size())
        throw InvalidInput(std::string(what) + ": " + std::to_string(weights.size()) +
                           " weights for " + std::to_string(control.size()) + " control points");
    for (std::size_t i = 0; i < weights.size(); ++i)
        if (!(weights[i] > 0.0) || !std::isfinite(weights[i]))
            throw InvalidInput(std::string(what) + ": weight " + std::to_string(i) +
                               " must be positive and finite, got " + readable_number(weights[i]));
}

} // namespace

void validate(const BSplineCurve& curve)
{
    check_direction(curve.degree, curve.control.size(), curve.knots, "B-spline curve");
    check_points(curve.control, curve.weights, "B-spline curve");
}

void validate(const BSplineSurface& s)
{
    if (s.control.size() != s.count_u * s.count_v)
        throw InvalidInput("B-spline surface: " + std::to_string(s.control.size()) +
                           " control points for a " + std::to_string(s.count_u) + " x " +
                           std::to_string(s.count_v) + " net");
    check_direction(s.degree_u, s.count_u, s.knots_u, "B-spline surface (u)");
    check_direction(s.degree_v, s.count_v, s.knots_v, "B-spline surface (v)");
    check_points(s.control, s.weights, "B-spline surface");
}

} // namespace colorsurf
