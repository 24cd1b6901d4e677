// SPDX-License-Identifier: MIT
// Synthetic scans with known ground truth as the fronts make them (`colorsurf synth`, the
// built-in sample of `colorsurf process`, tests of whole jobs): the scan, its truth as the report
// prints it, and the time taken. The synthesizers themselves are the synth module (synth/).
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
using synth::SynthResult;
using synth::SynthTruth;

struct Synthesized
{
    ScanCloud cloud;
    nlohmann::json truth; ///< {"params": the parameters used, ...the ground truth}
    double ms = 0.0;
};

/// The built-in sample scan of `colorsurf process` with no input: a rotating scan of the
/// painted vase with noise, spikes, the turntable and a few broken lines, as a real scan has.
SynthParams sample_scan_params();

/// The built-in sample scan itself (synthesized from sample_scan_params()), with its truth.
SynthResult sample_scan();

/// Truth of a synthetic scan as JSON: the parameters and, per kind, the indices of the points.
nlohmann::json to_json(const SynthParams& params, const SynthTruth& truth);
/// Truth of a synthetic depth frame in the same shape: "params" (mode "depth", the frame's
/// parameters, focal_length in pixels), spacing (the pixel pitch at 1 m) and the spike indices.
nlohmann::json to_json(const DepthFrameParams& params, const SynthTruth& truth);

/// A laser scan of one of the synthetic objects (synth/synth.h).
Synthesized synthesize(const SynthParams& params);
/// One depth-camera frame of an office corner (synth/depth_frame.h).
Synthesized synthesize(const DepthFrameParams& params);

} // namespace colorsurf::pipeline
