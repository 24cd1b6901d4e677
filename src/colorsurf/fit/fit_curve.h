// SPDX-License-Identifier: MIT
// Fitting B-spline curves to points (SPEC §6, thesis 4.1; The NURBS Book 9.2): parameters,
// knot vectors, interpolation through every point and least-squares approximation with the end
// points interpolated, and the fit's error (thesis 4.16).
#pragma once

#include "colorsurf/core/bspline.h"
#include "colorsurf/core/params.h"
#include "colorsurf/core/types.h"

#include <cstdint>
#include <span>
#include <vector>

namespace colorsurf::fit
{

/// How data points get their parameters ū_k in [0, 1] (thesis 4.5–4.6).
enum class Parameterization
{
    Uniform,
    Chord,
    Centripetal,
};

constexpr std::array<EnumWord<Parameterization>, 3> enum_words(Parameterization)
{
    return {
        {{Parameterization::Uniform, "uniform", "equal parameter steps"},
         {Parameterization::Chord, "chord", "steps in proportion to the distances between points"},
         {Parameterization::Centripetal, "centripetal",
          "in proportion to their square roots: follows sharp turns best"}}};
}

/// Where the interior knots go (thesis 4.7–4.9, SPEC §6).
enum class KnotPlacement
{
    Uniform,
    Average,
    DeBoor,
};

constexpr std::array<EnumWord<KnotPlacement>, 3> enum_words(KnotPlacement)
{
    return {{{KnotPlacement::Uniform, "uniform", "equal knot steps (thesis 4.7)"},
             {KnotPlacement::Average, "average", "the mean of p consecutive parameters (4.8)"},
             {KnotPlacement::DeBoor, "deboor",
              "de Boor's rule (4.9 as SPEC §6 corrects it): every span holds data"}}};
}

struct CurveFitParams
{
    std::uint32_t degree = 3;
    /// Control points as a % of the data points (CPN, thesis Table 4.1: 30–60 % fits well);
    /// 100 = interpolation. At least degree + 1 are used.
    double control_points = 30.0;
    std::uint32_t control_count = 0; ///< a number of control points instead (0: from the %)
    Parameterization param = Parameterization::Chord;
    KnotPlacement knots = KnotPlacement::DeBoor; ///< interpolation takes Average for DeBoor
};

/// The size of a B-spline fit as every user of one spells it (`fit`, `smooth --filter
/// bspline`): its degree and its control points as a % of the data.
template <class V>
void visit_bspline_size(std::uint32_t& degree, double& control_points, V&& v)
{
    v(degree, {.key = "degree",
               .help = "Degree of the B-spline",
               .min = 1.0,
               .max = 15.0,
               .unit = Unit::Count});
    v(control_points, {.key = "control_points",
                       .help = "Control points, % of the data points (100: interpolate)",
                       .min = 0.0,
                       .max = 100.0,
                       .min_open = true,
                       .unit = Unit::Percent});
}

/// The fields of CurveFitParams (core/params.h).
template <class V>
void visit_params(CurveFitParams& p, V&& v)
{
    visit_bspline_size(p.degree, p.control_points, v);
    v(p.control_count, {.key = "control_count",
                        .help = "Control points as a number (0: from --control-points)",
                        .max = 1e9,
                        .zero_derived = true,
                        .unit = Unit::Count,
                        .soft_max = 1000});
    v(p.param, {.key = "param", .help = "Parameterization of the data points"});
    v(p.knots, {.key = "knots", .help = "Knot placement"});
}

/// How far a fit is from its data: |C(ū_k) − Q_k| at the data parameters. `mean` is thesis
/// 4.16 (over the points the fit does not pass by construction: the interior ones), `max` over
/// all.
struct FitError
{
    double mean = 0.0;
    double max = 0.0;
};

struct CurveFit
{
    BSplineCurve curve;
    std::vector<double> params; ///< ū_k of each data point
    FitError error;
    CurveFitParams resolved; ///< control_count made concrete
    double penalty = 0.0;    ///< FitSystem::penalty(): > 0 when the system needed steadying
};

/// The parameters ū_0 = 0 < ... < ū_m = 1 of `points`.
/// \throws InvalidInput when two consecutive points coincide (their parameters would too; the
/// message names the index), for fewer than 2 points, or a non-finite point.
std::vector<double> parameterize(std::span<const Vec3d> points, Parameterization method);

/// A clamped knot vector (p + 1 zeros, the interior knots, p + 1 ones) for `count` control
/// points of degree p over the data parameters `params` (non-decreasing, 0 to 1).
std::vector<double> knot_vector(std::span<const double> params, int degree, std::size_t count,
                                KnotPlacement placement);

/// The knot placement a fit of `count` control points to `points` data points uses: as asked,
/// except that an interpolation (count == points) asked for DeBoor takes Average, the rule that
/// keeps its system well posed (P&T 9.8).
inline KnotPlacement knot_placement(KnotPlacement asked, std::size_t count, std::size_t points)
{
    return count == points && asked == KnotPlacement::DeBoor ? KnotPlacement::Average : asked;
}

/// The number of control points `params` asks for on `points` data points.
/// \throws InvalidInput when the data has fewer than degree + 1 points, or control_count is
/// outside [degree + 1, points].
std::size_t control_count(const CurveFitParams& params, std::size_t points);

/// \brief Fits a B-spline curve to `points` (SPEC §6): interpolation when the control points
/// are as many as the data (a banded solve, averaged knots), else least squares with both end
/// points interpolated (the normal equations NᵀN P = Nᵀ R by a banded Cholesky, thesis
/// 4.12–4.15). Allocates only the curve and O(n p) work space.
/// \throws InvalidInput for bad data (see parameterize, control_count) or parameters.
CurveFit fit_curve(std::span<const Vec3d> points, const CurveFitParams& params = {});

/// The linear system of a fit on fixed parameters and knots, set up and factored once and
/// solved for any number of data sets on those parameters (the rows of a surface): a banded LU
/// for interpolation (count == params.size()), else the banded Cholesky of NᵀN over the
/// interior control points.
class FitSystem
{
public:
    /// \throws InvalidInput when the data cannot determine the control points (a span
    /// without data: the system is singular).
    FitSystem(std::span<const double> params, std::span<const double> knots, int degree);

    std::size_t count() const { return count_; } ///< control points
    /// λ of the small first-difference penalty that steadied a near-singular least-squares
    /// system (control points nearly as many as the data); 0 when none was needed.
    double penalty() const { return penalty_; }
    /// The control points for `points` (one a parameter) into `control` (count()). Thread-safe.
    void solve(std::span<const Vec3d> points, std::span<Vec3d> control) const;

private:
    std::size_t count_ = 0;
    int degree_ = 3;
    bool interpolate_ = false;
    std::vector<std::size_t> first_;    ///< per data point: index of its first non-zero basis
    std::vector<double> basis_;         ///< per data point: its p + 1 basis functions
    std::size_t lower_ = 0, upper_ = 0; ///< band widths (interpolation)
    std::vector<double> band_;          ///< the factored band
    double penalty_ = 0.0;              ///< λ of the first-difference penalty (0: none was needed)
};

/// The error of `curve` at the data parameters.
FitError fit_error(const BSplineCurve& curve, std::span<const Vec3d> points,
                   std::span<const double> params);

} // namespace colorsurf::fit
