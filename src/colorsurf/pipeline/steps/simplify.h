// SPDX-License-Identifier: MIT
// The parameters of the "simplify" step: one of the five scan-line simplifiers or the voxel
// downsample (SPEC §5), color boundaries kept.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/scan/color_boundary.h"

#include <cstdint>

namespace colorsurf::pipeline
{

enum class SimplifyMethod
{
    Factor,
    Spatial,
    Height,
    Chord,
    Grid,
    Voxel,
};

constexpr std::array<EnumWord<SimplifyMethod>, 6> enum_words(SimplifyMethod)
{
    return {{{SimplifyMethod::Factor, "factor", "keep every n-th point of each line"},
             {SimplifyMethod::Spatial, "spatial",
              "keep a point once it is a least distance from the last kept one"},
             {SimplifyMethod::Height, "height",
              "keep a point where the line's height changes by a step"},
             {SimplifyMethod::Chord, "chord",
              "keep the points the line needs to stay within a tolerance (chord)"},
             {SimplifyMethod::Grid, "grid", "one point per cell of a grid over the lines"},
             {SimplifyMethod::Voxel, "voxel",
              "one point per voxel, lines ignored (unorganized clouds too)"}}};
}

/// Each method's own parameter (scale parameters at 0 derive from the point spacing) and the
/// color-boundary parameters they share.
struct SimplifyStepParams
{
    SimplifyMethod method = SimplifyMethod::Chord;
    std::uint32_t n = 2;    ///< factor
    double distance = 0.0;  ///< spatial
    double step = 0.0;      ///< height
    double tolerance = 0.0; ///< chord
    double cell = 0.0;      ///< grid
    bool color_mode = true; ///< grid: keep real points only (no color averaging)
    double voxel = 0.0;     ///< voxel
    scan::ColorBoundaryParams color;
};

template <class V>
void visit_params(SimplifyStepParams& p, V&& v)
{
    v(p.method, {.key = "method", .help = "Simplifier"});
    v(p.n, {.key = "n",
            .help = "factor: keep every n-th point",
            .min = 2.0,
            .applies = "method=factor",
            .unit = Unit::Count,
            .soft_max = 20});
    v(p.distance, {.key = "distance",
                   .help = "spatial: least distance (0: 3 x spacing)",
                   .min = 0.0,
                   .zero_derived = true,
                   .applies = "method=spatial",
                   .unit = Unit::Length,
                   .soft_max = 20});
    v(p.step, {.key = "step",
               .help = "height: step T (0: 3 x spacing)",
               .min = 0.0,
               .zero_derived = true,
               .applies = "method=height",
               .unit = Unit::Length,
               .soft_max = 20});
    v(p.tolerance, {.key = "tolerance",
                    .help = "chord: tolerance S (0: per point: 0.5 x the local spacing, at least "
                            "2.5 x the line's noise there)",
                    .min = 0.0,
                    .zero_derived = true,
                    .applies = "method=chord",
                    .unit = Unit::Length,
                    .soft_max = 10});
    v(p.cell, {.key = "cell",
               .help = "grid: longest cell T (0: 4 x spacing)",
               .min = 0.0,
               .zero_derived = true,
               .applies = "method=grid",
               .unit = Unit::Length,
               .soft_max = 20});
    v(p.color_mode, {.key = "color_mode",
                     .help = "grid: keep real points only (no color averaging)",
                     .flag = "--grid-plain",
                     .applies = "method=grid",
                     .flag_help = "grid: average cells (colors averaged)"});
    v(p.voxel, {.key = "voxel",
                .help = "voxel: voxel edge (0: 3 x spacing)",
                .min = 0.0,
                .zero_derived = true,
                .applies = "method=voxel",
                .unit = Unit::Length,
                .soft_max = 20});
    visit_params(p.color, v);
}

} // namespace colorsurf::pipeline
