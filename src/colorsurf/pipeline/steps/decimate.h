// SPDX-License-Identifier: MIT
// The parameters of the "decimate" step: the decimator's own, and whether to measure the result.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/mesh/decimate.h"

namespace colorsurf::pipeline
{

struct DecimateStepParams
{
    mesh::DecimateParams decimate;
    /// Also compare the result with the input (Hausdorff, mean distance, color error): on a
    /// large mesh that costs about as much as the decimation itself, so it is asked for
    /// (`colorsurf compare` measures any two meshes).
    bool quality = false;
};

template <class V>
void visit_params(DecimateStepParams& p, V&& v)
{
    visit_params(p.decimate, v);
    v(p.quality, {.key = "quality",
                  .help = "Also measure the result against the input (Hausdorff, mean "
                          "distance, color error; costs about as much as the decimation)"});
}

} // namespace colorsurf::pipeline
