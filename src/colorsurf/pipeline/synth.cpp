// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/synth.h"

#include "colorsurf/pipeline/pipeline.h"

namespace colorsurf::pipeline
{

Synthesized synthesize(const SynthParams& params)
{
    auto [result, ms] = timed([&] { return synth::synthesize(params); });
    return {std::move(result.cloud), to_json(params, result.truth), ms};
}

Synthesized synthesize(const DepthFrameParams& params)
{
    auto [result, ms] = timed([&] { return synth::synthesize_depth_frame(params); });
    return {std::move(result.cloud), to_json(params, result.truth), ms};
}

} // namespace colorsurf::pipeline
