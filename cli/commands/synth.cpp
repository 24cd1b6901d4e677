// SPDX-License-Identifier: MIT
// colorsurf synth OUT: a synthetic color scan with known ground truth.
#include "colorsurf/scan/synth.h"

#include "../common.h"
#include "colorsurf/io/file.h"
#include "colorsurf/pipeline/pipeline.h"

#include <fmt/format.h>
#include <memory>

namespace colorsurf::cli
{

void add_synth(CLI::App& app, Context& ctx)
{
    auto* cmd =
        app.add_subcommand("synth", "Write a synthetic color laser scan (ground truth known)");
    struct Options
    {
        std::string out, truth, mode = "rotating", object = "vase";
        scan::SynthParams p;
    };
    auto o = std::make_shared<Options>();
    Options& opt = *o;
    cmd->add_option("OUT", opt.out, "Output file")->required();
    cmd->add_option("--mode", opt.mode, "rotating or translating")
        ->check(CLI::IsMember({"rotating", "translating"}))
        ->capture_default_str();
    cmd->add_option("--object", opt.object, "sphere, vase, box or flowerpot")
        ->check(CLI::IsMember({"sphere", "vase", "box", "flowerpot"}))
        ->capture_default_str();
    cmd->add_option("--lines", opt.p.lines, "Scan lines")->capture_default_str();
    cmd->add_option("--points-per-line", opt.p.points_per_line, "Samples per line")
        ->capture_default_str();
    cmd->add_option("--size", opt.p.size, "Object height in scan units")->capture_default_str();
    cmd->add_option("--noise", opt.p.noise, "Noise sigma along the ray")->capture_default_str();
    cmd->add_option("--spikes", opt.p.spike_rate, "Fraction of points made spikes (0..0.2)")
        ->capture_default_str();
    cmd->add_option("--spike-height", opt.p.spike_height, "Spike offset (0 = size/10)");
    cmd->add_flag("--platform", opt.p.platform, "Also scan the platform under the object");
    cmd->add_option("--broken-lines", opt.p.broken_lines, "Stray short lines appended");
    cmd->add_option("--seed", opt.p.seed, "Random seed")->capture_default_str();
    cmd->add_option("--truth", opt.truth, "Write the ground truth as JSON to this file");
    add_common_flags(*cmd, ctx, false);
    cmd->callback(
        [&ctx, o]
        {
            const std::string& out = o->out;
            const std::string& truth = o->truth;
            const std::string& mode = o->mode;
            const std::string& object = o->object;
            scan::SynthParams& p = o->p;
            io::format_of(out);
            p.mode = scan_mode_from_string(mode);
            p.object = scan::synth_object_from_string(object);
            auto [result, ms] = pipeline::timed([&] { return scan::synthesize(p); });
            write_output(result.cloud, {}, out, {}, ctx);
            if (!truth.empty())
            {
                io::AtomicWriter w(truth);
                w.write(pipeline::to_json(p, result.truth).dump(1) + "\n");
                w.commit();
            }
            nlohmann::json j = counts(0, result.cloud.size(), 0, 0, ms);
            j["params"] = pipeline::to_json(p, result.truth)["params"];
            j["lines"] = result.cloud.line_count();
            finish(ctx, j,
                   fmt::format("{}: {} {} scan of a {}, {} points in {} lines ({:.0f} ms)\n", out,
                               mode, "synthetic", object, result.cloud.size(),
                               result.cloud.line_count(), ms));
        });
}

} // namespace colorsurf::cli
