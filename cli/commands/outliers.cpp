// SPDX-License-Identifier: MIT
// colorsurf outliers IN OUT: statistical or radius outlier removal for unorganized clouds.
#include "colorsurf/scan/outliers.h"

#include "../common.h"
#include "colorsurf/pipeline/pipeline.h"

#include <memory>

namespace colorsurf::cli
{

void add_outliers(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand("outliers",
                                   "Remove outliers: statistical (--k, --std) or radius (--radius, "
                                   "--min-neighbors)");
    struct Options
    {
        std::string in, out;
        scan::StatisticalOutlierParams stat;
        scan::RadiusOutlierParams radius;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("IN", o->in, "Input cloud")->required();
    cmd->add_option("OUT", o->out, "Output cloud")->required();
    auto* k = cmd->add_option("--k", o->stat.k, "Neighbours per point")
                  ->check(CLI::Range(1u, 256u))
                  ->capture_default_str();
    auto* sd = cmd->add_option("--std", o->stat.std_ratio, "Sigmas above the mean distance")
                   ->check(CLI::NonNegativeNumber)
                   ->capture_default_str();
    auto* r = cmd->add_option("--radius", o->radius.radius,
                              "Radius (default 4 x median nearest-neighbour distance)")
                  ->check(CLI::NonNegativeNumber);
    auto* m = cmd->add_option("--min-neighbors", o->radius.min_neighbors,
                              "Fewest neighbours within the radius")
                  ->check(CLI::PositiveNumber)
                  ->capture_default_str();
    r->excludes(k)->excludes(sd);
    m->excludes(k)->excludes(sd);
    add_common_flags(*cmd, ctx, true);
    cmd->callback(
        [&ctx, o, r, m]
        {
            const bool by_radius = r->count() > 0 || m->count() > 0;
            run_scan_step(
                ctx, "outliers", o->in, o->out,
                [&](const ScanCloud& cloud)
                {
                    const ProgressBar bar(ctx);
                    const Progress* p = bar.get();
                    auto [res, ms] = pipeline::timed(
                        [&]
                        {
                            return by_radius ? scan::remove_radius_outliers(cloud, o->radius, p)
                                             : scan::remove_statistical_outliers(cloud, o->stat, p);
                        });
                    StepOutput s;
                    s.cloud = select_points(cloud, res.keep);
                    s.ms = ms;
                    if (by_radius)
                        s.params = {{"method", "radius"},
                                    {"radius", res.threshold},
                                    {"min_neighbors", o->radius.min_neighbors}};
                    else
                        s.params = {{"method", "statistical"},
                                    {"k", o->stat.k},
                                    {"std", o->stat.std_ratio},
                                    {"threshold", res.threshold}};
                    return s;
                });
        });
}

} // namespace colorsurf::cli
