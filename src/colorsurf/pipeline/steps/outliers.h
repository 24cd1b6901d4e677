// SPDX-License-Identifier: MIT
// The parameters of the "outliers" step: statistical or radius outlier removal.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/scan/outliers.h"

namespace colorsurf::pipeline
{

enum class OutlierMethod
{
    Statistical,
    Radius,
};

constexpr std::array<EnumWord<OutlierMethod>, 2> enum_words(OutlierMethod)
{
    return {{{OutlierMethod::Statistical, "statistical",
              "remove points whose mean distance to their k neighbours is far above the mean"},
             {OutlierMethod::Radius, "radius",
              "remove points with too few neighbours within a radius"}}};
}

struct OutlierStepParams
{
    OutlierMethod method = OutlierMethod::Statistical;
    scan::StatisticalOutlierParams statistical;
    scan::RadiusOutlierParams radius;
};

template <class V>
void visit_params(OutlierStepParams& p, V&& v)
{
    v(p.method, {.key = "method", .help = "Outlier test"});
    v(p.statistical.k, {.key = "k",
                        .help = "statistical: neighbours per point",
                        .min = 1.0,
                        .max = 256.0,
                        .applies = "method=statistical",
                        .unit = Unit::Count});
    v(p.statistical.std_ratio, {.key = "std",
                                .help = "statistical: sigmas above the mean distance",
                                .min = 0.0,
                                .applies = "method=statistical",
                                .unit = Unit::Sigmas,
                                .soft_max = 5});
    v(p.radius.radius, {.key = "radius",
                        .help = "radius: the radius (0: 4 x median nearest-neighbour distance)",
                        .min = 0.0,
                        .zero_derived = true,
                        .applies = "method=radius",
                        .unit = Unit::Length,
                        .soft_max = 20});
    v(p.radius.min_neighbors, {.key = "min_neighbors",
                               .help = "radius: fewest neighbours within the radius",
                               .min = 1.0,
                               .flag = "--min-neighbors",
                               .applies = "method=radius",
                               .unit = Unit::Count,
                               .soft_max = 50});
}

} // namespace colorsurf::pipeline
