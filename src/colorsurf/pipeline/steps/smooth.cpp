// SPDX-License-Identifier: MIT
// Step "smooth": scan-line smoothing, positions only (SPEC §4).
#include "colorsurf/scan/smooth.h"

#include "colorsurf/pipeline/steps/steps.h"

namespace colorsurf::pipeline
{

Step smooth_step()
{
    return {
        .key = "smooth",
        .title = "smooth",
        .summary = "Smooth along scan lines (median, mean, gaussian)",
        .details = "Each line is smoothed in pieces between its line breaks (missing samples, "
                   "jumps over the local spacing; also jumps longer than --max-gap when given); "
                   "the ends of a piece stay fixed. Colors stay with their points.",
        // Off in the job: measured against the input, and against a frame's true surface when its
        // noise is shared by neighbours, it moves the mesh away (docs/FIDELITY.md).
        .on_by_default = false,
        .defaults = [] { return StepParams(scan::SmoothParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            StepOutcome out;
            out.params = params_to_json(StepParams(
                scan::smooth_lines(state.cloud, params.as<scan::SmoothParams>(), ctx.progress)));
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
