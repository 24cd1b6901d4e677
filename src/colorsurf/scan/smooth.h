// SPDX-License-Identifier: MIT
// Scan-line smoothing (SPEC §4, thesis 3.2.2): positions only, colors untouched, ends fixed.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/fit/fit_curve.h"

#include <cstdint>

namespace colorsurf::scan
{

enum class SmoothFilter
{
    Median,
    Mean,
    Gaussian,
    BSpline,
};

constexpr std::array<EnumWord<SmoothFilter>, 4> enum_words(SmoothFilter)
{
    return {{{SmoothFilter::Median, "median",
              "per-coordinate median of the window: removes spikes, keeps steps"},
             {SmoothFilter::Mean, "mean", "box average of the window (thesis 3.5)"},
             {SmoothFilter::Gaussian, "gaussian",
              "Gaussian weights along the line, optionally with Taubin's anti-shrink"},
             {SmoothFilter::BSpline, "bspline",
              "a least-squares B-spline with fewer control points (thesis 4.1.3)"}}};
}

struct SmoothParams
{
    SmoothFilter filter = SmoothFilter::Gaussian;
    std::uint32_t window = 5;     ///< odd, >= 3: points in the window centred on each point
    std::uint32_t iterations = 1; ///< >= 1
    double sigma = 0.0;           ///< Gaussian sigma in samples; 0 = window / 4
    bool anti_shrink = true;      ///< Gaussian only: a λ step then a μ step (Taubin, 4.3.2)
    double lambda = 0.5;          ///< 0 < λ <= 1
    double mu = -0.53;            ///< μ < -λ (k_PB = 1/λ + 1/μ ≈ 0.11)
    std::uint32_t degree = 3;     ///< BSpline: degree of the fitted curves
    double control_points = 30.0; ///< BSpline: control points, % of a piece's points (fewer =
                                  ///< smoother; 100 leaves the points as they are)
    double max_gap = 0.0; ///< a jump longer than this splits a line into pieces smoothed apart
                          ///< (each piece keeps its ends); 0 = none: only line breaks split
                          ///< (ScanCloud::line_break, found by find_line_breaks when absent)
};

/// The fields of SmoothParams (core/params.h).
template <class V>
void visit_params(SmoothParams& p, V&& v)
{
    v(p.filter, {.key = "filter", .help = "Filter along the line"});
    v(p.window, {.key = "window",
                 .help = "Window length, points",
                 .min = 3.0,
                 .max = 1001.0,
                 .odd = true,
                 .applies = "filter=median|mean|gaussian",
                 .unit = Unit::Samples});
    v(p.iterations,
      {.key = "iterations", .help = "Passes", .min = 1.0, .max = 1000.0, .unit = Unit::Count});
    v(p.sigma, {.key = "sigma",
                .help = "Gaussian sigma in samples (0: window / 4)",
                .min = 0.0,
                .zero_derived = true,
                .applies = "filter=gaussian",
                .unit = Unit::Samples,
                .soft_max = 100});
    v(p.anti_shrink,
      {.key = "anti_shrink",
       .help = "Gaussian: a Taubin mu step after each lambda step, so lines do not shrink",
       .flag = "--no-anti-shrink",
       .applies = "filter=gaussian",
       .flag_help = "Gaussian without the Taubin mu step (lines shrink)"});
    v(p.lambda, {.key = "lambda",
                 .help = "Taubin lambda",
                 .min = 0.0,
                 .max = 1.0,
                 .min_open = true,
                 .applies = "filter=gaussian"});
    v(p.mu, {.key = "mu",
             .help = "Taubin mu (< -lambda)",
             .min = -10.0,
             .max = 0.0,
             .applies = "filter=gaussian"});
    fit::visit_bspline_size(p.degree, p.control_points, v);
    v(p.max_gap, {.key = "max_gap",
                  .help = "Also split lines at jumps longer than this (0: only at line breaks: "
                          "missing samples, jumps over the local spacing)",
                  .min = 0.0,
                  .zero_derived = true,
                  .unit = Unit::Length,
                  .soft_max = 20});
}

/// The parameters with the data-derived defaults filled in.
/// \throws InvalidInput naming the SmoothParams field that is out of range.
SmoothParams resolve(const SmoothParams& params, const ScanCloud& cloud);

/// \brief Smooths every scan line in place (SPEC §4; BSpline: §6, thesis 4.1.3). Near the ends of a
/// piece the window shrinks symmetrically, so the ends stay fixed and nothing is dragged towards
/// them. Pieces are split at line breaks (missing samples, jumps relative to the local spacing) and
/// at jumps longer than max_gap when it is set. Parallel over lines; results do not depend on the
/// thread count. Reports to `progress` per block of lines. \returns the resolved parameters used.
/// \throws Cancelled once `progress` is cancelled (the cloud is then partly smoothed).
SmoothParams smooth_lines(ScanCloud& cloud, const SmoothParams& params = {},
                          const Progress* progress = nullptr);

} // namespace colorsurf::scan
