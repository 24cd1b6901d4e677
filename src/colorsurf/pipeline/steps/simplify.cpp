// SPDX-License-Identifier: MIT
// Step "simplify": chord simplification of the scan lines, color boundaries kept (SPEC §5). The
// other simplifiers are methods of `colorsurf simplify`.
#include "colorsurf/scan/simplify.h"

#include "colorsurf/pipeline/steps/steps.h"
#include "colorsurf/scan/color_boundary.h"

namespace colorsurf::pipeline
{

Step simplify_step()
{
    return {
        .key = "simplify",
        .title = "simplify chord",
        .summary = "Simplify scan lines by chord tolerance, keeping color boundaries",
        .details = "Every removed point lies within the tolerance of the kept polyline; line "
                   "ends, line breaks and color boundaries are always kept.",
        .defaults = [] { return StepParams(scan::ChordParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            scan::ChordParams p = params.as<scan::ChordParams>();
            state.cloud =
                select_points(state.cloud, scan::simplify_chord(state.cloud, p, ctx.progress));
            StepOutcome out;
            // The tolerance stays 0 when it is derived per point (local_chord_tolerance).
            const bool per_point = p.tolerance == 0.0;
            if (p.color.threshold == 0.0)
                p.color.threshold = scan::default_threshold(p.color.metric);
            out.params = params_to_json(StepParams(p));
            out.params["tolerance_per_point"] = per_point;
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
