// SPDX-License-Identifier: MIT
// Step "outliers": statistical or radius outlier removal, for any cloud (no scan lines needed).
// Off in the job by default: scan lines are cleaned by despike.
#include "colorsurf/pipeline/steps/outliers.h"

#include "colorsurf/pipeline/steps/steps.h"

namespace colorsurf::pipeline
{

Step outliers_step()
{
    return {
        .key = "outliers",
        .title = "outliers",
        .summary = "Remove outliers: statistical (--k, --std) or radius (--radius, "
                   "--min-neighbors)",
        .details = "statistical: a point whose mean distance to its k nearest neighbours is more "
                   "than --std sigmas above the mean of all points is an outlier (as PCL's "
                   "StatisticalOutlierRemoval). radius: a point with fewer than --min-neighbors "
                   "other points within --radius is one.",
        .on_by_default = false,
        .needs_lines = false,
        .deletes = true,
        .defaults = [] { return StepParams(OutlierStepParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            OutlierStepParams p = params.as<OutlierStepParams>();
            const bool radius = p.method == OutlierMethod::Radius;
            const scan::OutlierResult r =
                radius
                    ? scan::remove_radius_outliers(state.cloud, p.radius, ctx.progress)
                    : scan::remove_statistical_outliers(state.cloud, p.statistical, ctx.progress);
            const std::size_t before = state.cloud.size();
            state.cloud = select_points(state.cloud, r.keep);
            if (radius)
                p.radius.radius = r.threshold; // the radius used
            StepOutcome out;
            out.kept = r.keep;
            out.params = params_to_json(StepParams(p));
            out.extra = {{"threshold", r.threshold}};
            if (!radius)
                out.extra.update({{"mean_distance", r.mean_distance}, {"sigma", r.sigma}});
            if (auto w = removal_warning(
                    "outliers", before, state.cloud.size(),
                    param_names(
                        ctx, "outliers", params,
                        radius ? std::initializer_list<std::string_view>{"radius", "min_neighbors"}
                               : std::initializer_list<std::string_view>{"k", "std"}));
                !w.empty())
                out.warnings.push_back(std::move(w));
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
