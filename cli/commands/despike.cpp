// SPDX-License-Identifier: MIT
// colorsurf despike IN OUT: spike deletion along scan lines (SPEC §3).
#include "../common.h"
#include "colorsurf/pipeline/pipeline.h"
#include "colorsurf/scan/spikes.h"

#include <memory>

namespace colorsurf::cli
{

void add_despike(CLI::App& app, Context& ctx)
{
    auto* cmd =
        app.add_subcommand("despike", "Delete spikes along scan lines (angle, chord height)");
    struct Options
    {
        std::string in, out;
        scan::SpikeParams p;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("IN", o->in, "Input scan")->required();
    cmd->add_option("OUT", o->out, "Output scan")->required();
    cmd->footer("A run of up to --max-run points is a spike when every point of it turns by more "
                "than --max-angle AND stands higher than --max-height off the chord from the "
                "last kept point to the point after the run, AND the line comes back there. "
                "The default height follows the data where each point is: 3 x the local "
                "spacing (grows with range in a scanner's frame) and 6 x the line's own noise "
                "around it (range noise, depth-quantization steps), whichever is larger.");
    cmd->add_option("--max-angle", o->p.max_angle_deg, "Curvature-angle limit, degrees")
        ->check(CLI::Range(1e-9, 180.0).description("in (0, 180]"))
        ->capture_default_str();
    cmd->add_option("--max-height", o->p.max_height,
                    "Chord-height limit, scan units (default: derived per point, see below)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--max-run", o->p.max_run, "Longest run of spike points judged as one")
        ->check(CLI::Range(1u, 8u))
        ->capture_default_str();
    add_common_flags(*cmd, ctx, true);
    cmd->callback(
        [&ctx, o]
        {
            run_scan_step(
                ctx, "despike", o->in, o->out,
                [&](const ScanCloud& cloud)
                {
                    const ProgressBar bar(ctx);
                    auto [r, ms] = pipeline::timed(
                        [&] { return scan::remove_spikes(cloud, o->p, bar.get()); });
                    StepOutput s;
                    s.cloud = select_points(cloud, r.keep);
                    s.ms = ms;
                    s.params = {{"max_angle", r.params.max_angle_deg},
                                {"max_height", r.params.max_height},
                                {"max_run", r.params.max_run}};
                    s.extra = {{"single_spikes", r.single_spikes}, {"run_spikes", r.run_spikes}};
                    if (auto w = pipeline::removal_warning("despike", cloud.size(), s.cloud.size(),
                                                           "--max-height, --max-angle");
                        !w.empty())
                        ctx.diagnostics.warn(o->in + ": " + w);
                    return s;
                });
        });
}

} // namespace colorsurf::cli
