// SPDX-License-Identifier: MIT
// Step "despike": spike deletion along scan lines (SPEC §3).
#include "colorsurf/pipeline/steps/steps.h"
#include "colorsurf/scan/spikes.h"

namespace colorsurf::pipeline
{

Step despike_step()
{
    return {
        .key = "despike",
        .title = "despike",
        .summary = "Delete spikes along scan lines (angle, chord height)",
        .details = "A run of up to --max-run points is a spike when every point of it turns by "
                   "more than --max-angle AND stands higher than --max-height off the chord from "
                   "the last kept point to the point after the run, AND the line comes back "
                   "there. The default height follows the data where each point is: 3 x the "
                   "local spacing (grows with range in a scanner's frame), 6 x the line's own "
                   "noise around it (range noise, depth-quantization steps) and, seen from a "
                   "sensor, 2 x the typical depth step at that range (one disparity level), "
                   "whichever is largest.",
        .deletes = true,
        .defaults = [] { return StepParams(scan::SpikeParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            const scan::SpikeResult r =
                scan::remove_spikes(state.cloud, params.as<scan::SpikeParams>(), ctx.progress);
            const std::size_t before = state.cloud.size();
            state.cloud = select_points(state.cloud, r.keep);
            StepOutcome out;
            out.kept = r.keep;
            out.params = params_to_json(StepParams(r.params));
            out.extra = {{"single_spikes", r.single_spikes}, {"run_spikes", r.run_spikes}};
            if (auto w = removal_warning(
                    "despike", before, state.cloud.size(),
                    param_names(ctx, "despike", params, {"max_height", "max_angle"}));
                !w.empty())
                out.warnings.push_back(std::move(w));
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
