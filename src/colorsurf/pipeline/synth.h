// SPDX-License-Identifier: MIT
// Synthetic scans with known ground truth as the fronts make them (`colorsurf synth`, tests of
// whole jobs): the scan, its truth as the report prints it, and the time taken.
#pragma once

#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/synth/depth_frame.h"
#include "colorsurf/synth/synth.h"

#include <nlohmann/json.hpp>

namespace colorsurf::pipeline
{

using synth::DepthFrameParams;
using synth::synth_object_from_string;
using synth::SynthObject;
using synth::SynthParams;

struct Synthesized
{
    ScanCloud cloud;
    nlohmann::json truth; ///< {"params": the parameters used, ...the ground truth}
    double ms = 0.0;
};

/// A laser scan of one of the synthetic objects (synth/synth.h).
Synthesized synthesize(const SynthParams& params);
/// One depth-camera frame of an office corner (synth/depth_frame.h).
Synthesized synthesize(const DepthFrameParams& params);

} // namespace colorsurf::pipeline
