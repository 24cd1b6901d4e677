// SPDX-License-Identifier: MIT
// Color distances, written once for every module: the RGB metrics of the thesis (3.7, 3.8) and
// CIE76 ΔE through CIE L*a*b* (sRGB, D65).
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/types.h"

#include <array>

namespace colorsurf
{

enum class ColorMetric
{
    L1,
    L2,
    DeltaE76,
};

constexpr std::array<EnumWord<ColorMetric>, 3> enum_words(ColorMetric)
{
    return {{{ColorMetric::L1, "l1", "|dR| + |dG| + |dB|, 0..765 (thesis 3.8)"},
             {ColorMetric::L2, "l2", "Euclidean RGB distance, 0..441 (thesis 3.7)"},
             {ColorMetric::DeltaE76, "deltae76",
              "CIE76 ΔE in L*a*b* (D65): perceptual, about 2.3 is just noticeable"}}};
}

/// The color-boundary threshold tau when none is given: L1 75 (the thesis finds 50..100 good),
/// L2 45, ΔE76 20. \throws InvalidInput on a value that is not a ColorMetric.
double default_threshold(ColorMetric metric);

/// The color-boundary fields (on, metric, tau) as every step that keeps color boundaries spells
/// them: scan-line simplification and mesh decimation (core/params.h).
template <class V>
void visit_color_boundary(bool& enabled, ColorMetric& metric, double& tau, V&& v)
{
    v(enabled, {.key = "color_boundary",
                .help = "Keep color boundaries",
                .flag = "--no-color-boundary",
                .flag_help = "Do not keep color boundaries"});
    v(metric, {.key = "color_metric", .help = "Color distance", .applies = "color_boundary=true"});
    v(tau, {.key = "tau",
            .help = "Color-boundary threshold tau (0: per metric; L1: 75)",
            .min = 0.0,
            .flag = "--color-boundary",
            .zero_derived = true,
            .applies = "color_boundary=true",
            .unit = Unit::ColorDistance,
            .soft_max = 255});
}

/// CIE L*a*b* of an 8-bit sRGB color: sRGB companding (a 256-entry table), the sRGB matrix to
/// XYZ, D65 white taken as the matrix's row sums so that white is exactly L* 100, a* = b* = 0.
std::array<float, 3> to_lab(Rgb8 color);

/// The same for a color between 8-bit values (0..255 a channel, e.g. interpolated on a face).
Vec3d to_lab(const Vec3d& rgb);

/// Color distance of two colors in `metric` (L1 eq. 3.8, L2 eq. 3.7, or CIE76 ΔE in Lab).
/// \throws InvalidInput on a value that is not a ColorMetric.
double color_distance(Rgb8 a, Rgb8 b, ColorMetric metric);

} // namespace colorsurf
