// SPDX-License-Identifier: MIT
// Step "delete_broken_lines": stray lines of a few returns off the object (SPEC §2).
#include "colorsurf/pipeline/steps/steps.h"
#include "colorsurf/scan/select.h"

namespace colorsurf::pipeline
{

Step delete_broken_lines_step()
{
    return {
        .key = "delete_broken_lines",
        .title = "delete broken lines",
        .summary = "Delete broken lines: too few points or too short against the scan's lines",
        .details = "A line is broken when it has fewer than --min-points points, is shorter than "
                   "--min-length, or has fewer points or a shorter polyline than --min-share of "
                   "the scan's median line.",
        .deletes = true,
        .defaults = [] { return StepParams(scan::BrokenLineParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            const auto& p = params.as<scan::BrokenLineParams>();
            const std::size_t before = state.cloud.size();
            StepOutcome out;
            out.kept = outside(scan::select_broken_lines(state.cloud, p));
            state.cloud = select_points(state.cloud, *out.kept);
            out.params = params_to_json(params);
            if (auto w = removal_warning("delete broken lines", before, state.cloud.size(),
                                         param_names(ctx, "delete_broken_lines", params,
                                                     {"min_points", "min_length", "min_share"}));
                !w.empty())
                out.warnings.push_back(std::move(w));
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
