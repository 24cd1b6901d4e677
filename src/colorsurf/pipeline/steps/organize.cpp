// SPDX-License-Identifier: MIT
// Step "organize": an unorganized cloud with its sensor's pose made the organized frame the
// sensor saw (issue 31), so that the line steps and the mesh work on it as on any scan.
#include "colorsurf/scan/organize.h"

#include "colorsurf/pipeline/steps/steps.h"

namespace colorsurf::pipeline
{

Step organize_step()
{
    return {
        .key = "organize",
        .title = "organize",
        .summary = "Put an unorganized cloud into its sensor's grid: scan lines from a viewpoint",
        .details = "The points are projected into the grid the sensor at --viewpoint saw them on "
                   "(a PCD's VIEWPOINT when the file has one): a frame's image rows (pinhole) or "
                   "a scanner's profiles round its --up axis (spherical), the cell the points' "
                   "own angular spacing unless --step-deg gives it. Where several points fall in "
                   "one cell the nearest is kept. The result has scan lines, sample indices and "
                   "line breaks as an organized frame, with every channel. Without a viewpoint "
                   "nothing is organized (a warning).",
        .on_by_default = false,
        .needs_lines = false,
        .defaults = [] { return StepParams(scan::OrganizeParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            const auto& p = params.as<scan::OrganizeParams>();
            if (!p.viewpoint)
            {
                // As delete_region without a region: nothing to do, said so.
                StepOutcome none;
                none.params = params_to_json(params);
                none.warnings.push_back("no viewpoint given (" +
                                        param_names(ctx, "organize", params, {"viewpoint"}) +
                                        ", or a file with a sensor pose): nothing organized");
                return none;
            }
            scan::OrganizeResult r = scan::organize(state.cloud, p, ctx.progress);
            StepOutcome out;
            scan::OrganizeParams used = p;
            used.model = r.stats.model;
            if (used.step_deg == 0.0)
                used.step_deg = r.stats.step_deg[0];
            out.params = params_to_json(StepParams(used));
            const scan::OrganizeStats& s = r.stats;
            out.extra = {{"model", to_word(s.model)},
                         {"rows", s.rows},
                         {"columns", s.columns},
                         {"cells", s.cells},
                         {"merged", s.merged},
                         {"unseen", s.unseen},
                         {"step_deg", {s.step_deg[0], s.step_deg[1]}}};
            const std::size_t dropped = r.stats.merged + r.stats.unseen;
            if (double(dropped) > kRemovalWarningShare * double(state.cloud.size()))
                out.warnings.push_back(
                    std::to_string(r.stats.merged) +
                    " points shared a cell with a nearer one and " +
                    std::to_string(r.stats.unseen) + " were not visible, of " +
                    std::to_string(state.cloud.size()) + ": is the viewpoint the sensor's? (" +
                    param_names(ctx, "organize", params, {"viewpoint", "step_deg"}) + ")");
            state.cloud = std::move(r.cloud);
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
