// SPDX-License-Identifier: MIT
// Step "simplify": the scan-line simplifiers and the voxel downsample, color boundaries kept
// (SPEC §5); chord simplification by default.
#include "colorsurf/pipeline/steps/simplify.h"

#include "colorsurf/core/spacing.h"
#include "colorsurf/pipeline/steps/steps.h"
#include "colorsurf/scan/simplify.h"

namespace colorsurf::pipeline
{

Step simplify_step()
{
    return {
        .key = "simplify",
        .title = "simplify",
        .summary = "Simplify scan lines (factor, spatial, height, chord, grid) or a cloud (voxel)",
        .details = "chord: every removed point lies within the tolerance of the kept polyline. "
                   "Line ends, line breaks and color boundaries are always kept (all but voxel).",
        .on_by_default = false, // the job meshes every point and decimates (issue 26)
        .defaults = [] { return StepParams(SimplifyStepParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            // Data-derived scales are resolved here, once, and passed on: the report prints what
            // the algorithm used, and the spacing is not measured twice.
            SimplifyStepParams p = params.as<SimplifyStepParams>();
            const ScanCloud& in = state.cloud;
            const Progress* progress = ctx.progress;
            ScanCloud out;
            switch (p.method)
            {
            case SimplifyMethod::Factor:
                out = select_points(in, scan::simplify_factor(in, {p.n, p.color}, progress));
                break;
            case SimplifyMethod::Spatial:
                p.distance = scan::resolve_scale(p.distance, scan::kSpatialSpacingFactor, in);
                out =
                    select_points(in, scan::simplify_spatial(in, {p.distance, p.color}, progress));
                break;
            case SimplifyMethod::Height:
                p.step = scan::resolve_scale(p.step, scan::kHeightSpacingFactor, in);
                if (const double finest = scan::finest_step(in); p.step < finest)
                    throw InvalidInput(
                        param_names(ctx, "simplify", params, {"step"}) + " " +
                        readable_number(p.step) + " is below what the coordinates resolve (" +
                        readable_number(finest) + ", a millionth of the scan's size)");
                out = scan::simplify_height(in, {p.step, p.color}, progress).cloud;
                break;
            case SimplifyMethod::Chord:
                // The tolerance stays 0 when it is derived per point (local_chord_tolerance).
                out = select_points(in, scan::simplify_chord(in, {p.tolerance, p.color}, progress));
                break;
            case SimplifyMethod::Grid:
                p.cell = scan::resolve_scale(p.cell, scan::kGridSpacingFactor, in);
                out = scan::simplify_grid(in, {p.cell, p.color_mode, p.color}, progress);
                break;
            case SimplifyMethod::Voxel:
                p.voxel = scan::resolve_scale(p.voxel, scan::kVoxelSpacingFactor, in);
                out = select_points(in, scan::downsample_voxel(in, {p.voxel}, progress));
                break;
            }
            if (p.color.threshold == 0.0)
                p.color.threshold = default_threshold(p.color.metric);
            StepOutcome outcome;
            outcome.name = "simplify " + std::string(to_word(p.method));
            outcome.params = params_to_json(StepParams(p));
            if (p.method == SimplifyMethod::Chord)
                outcome.params["tolerance_per_point"] = p.tolerance == 0.0;
            state.cloud = std::move(out);
            return outcome;
        },
        .lines_needed = [](const StepParams& params)
        { return params.as<SimplifyStepParams>().method != SimplifyMethod::Voxel; },
    };
}

} // namespace colorsurf::pipeline
