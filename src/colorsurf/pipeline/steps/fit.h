// SPDX-License-Identifier: MIT
// The parameters of the "fit" step (SPEC §6): B-spline curves through scan lines or a B-spline
// surface over the scan, and the CPN table of thesis Table 4.1.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/fit/fit_curve.h"

#include <vector>

namespace colorsurf::pipeline
{

/// What the fit step makes.
enum class FitTarget
{
    Surface,
    AllLines,
    Curve,
};

constexpr std::array<EnumWord<FitTarget>, 3> enum_words(FitTarget)
{
    return {{{FitTarget::Surface, "surface",
              "one surface over every line, resampled to a grid by arc length"},
             {FitTarget::AllLines, "all_lines", "one curve per scan line"},
             {FitTarget::Curve, "curve", "the curve of one line"}}};
}

struct FitStepParams
{
    FitTarget target = FitTarget::Surface;
    std::uint32_t line = 0;    ///< Curve: the scan line, from 0
    fit::CurveFitParams fit;   ///< for surfaces, in both directions
    std::uint32_t columns = 0; ///< Surface: grid columns (0: the median points per line)
};

template <class V>
void visit_params(FitStepParams& p, V&& v)
{
    v(p.target, {.key = "target", .help = "What to fit", .flag = "-"});
    v(p.line, {.key = "line",
               .help = "The scan line of a curve fit",
               .max = 4e9,
               .flag = "-",
               .unit = Unit::Count});
    visit_params(p.fit, v);
    v(p.columns, {.key = "columns",
                  .help = "Surface grid columns per line (0: the median points per line)",
                  .max = 1e6,
                  .zero_derived = true,
                  .unit = Unit::Count,
                  .soft_max = 2000});
}

/// One row of the CPN table (thesis Table 4.1).
struct CpnRow
{
    double control_points = 0.0; ///< %
    std::size_t control_count = 0;
    double mean_error = 0.0;
    double max_error = 0.0;
    double ms = 0.0;
};

/// The fit of `params` repeated at each CPN % of `percents` (thesis Table 4.1: error against
/// the number of control points).
/// \throws InvalidInput as the fit step does.
std::vector<CpnRow> cpn_table(const ScanCloud& cloud, const FitStepParams& params,
                              const std::vector<double>& percents);

} // namespace colorsurf::pipeline
