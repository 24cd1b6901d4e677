// SPDX-License-Identifier: MIT
// colorsurf synth OUT: a synthetic color scan, or a depth-camera frame, with known ground truth.
#include "colorsurf/pipeline/synth.h"

#include "../common.h"
#include "colorsurf/io/file.h"
#include "colorsurf/pipeline/pipeline.h"

#include <array>
#include <charconv>
#include <fmt/format.h>
#include <memory>
#include <span>

namespace colorsurf::cli
{

namespace
{

// The synthesizer names a field by its struct ("SynthParams.lines * SynthParams.points_per_line
// = ..."): the user typed its flag.
template <class P, class F>
pipeline::Synthesized named_as_flags(P& params, F&& run)
{
    try
    {
        return run();
    }
    catch (const TooLarge&)
    {
        throw; // names its flag itself
    }
    catch (const InvalidParameter& e)
    {
        throw InvalidParameter(front_names(e.what(), param_fields(params), flag_of));
    }
}

} // namespace

void add_synth(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "synth", "Write a synthetic color laser scan or depth-camera frame (ground truth known)");
    cmd->footer(
        "--mode depth: one RGB-D frame (metres, camera coordinates, rows are the scan lines) of "
        "an office corner, as a structured-light camera takes it. It takes --width, --height, "
        "--fov, --noise (a scale: sigma(z) = NOISE * 1.5 mm * z^2), --noise-correlation, "
        "--quantization, --dropouts, "
        "--spikes (0..0.05), --no-shadow and --seed; --object, --lines, --points-per-line, "
        "--size, --spike-height, --platform and --broken-lines are for the laser scan modes "
        "only, as the depth flags are for depth only.");
    struct Options
    {
        std::string out, truth, mode = "rotating", object = "vase";
        pipeline::SynthParams p;
        pipeline::DepthFrameParams depth;
        bool no_shadow = false;
    };
    auto o = std::make_shared<Options>();
    Options& opt = *o;
    cmd->add_option("OUT", opt.out, "Output file")->required();
    cmd->add_option("--mode", opt.mode, "rotating, translating (laser scans) or depth (a frame)")
        ->check(CLI::IsMember({"rotating", "translating", "depth"}))
        ->capture_default_str();
    cmd->add_option("--object", opt.object, "sphere, vase, box or flowerpot")
        ->check(CLI::IsMember({"sphere", "vase", "box", "flowerpot"}))
        ->capture_default_str();
    cmd->add_option("--lines", opt.p.lines, "Scan lines")->capture_default_str();
    cmd->add_option("--points-per-line", opt.p.points_per_line, "Samples per line")
        ->capture_default_str();
    cmd->add_option("--size", opt.p.size, "Object height in scan units")->capture_default_str();
    cmd->add_option("--noise", opt.p.noise,
                    "Noise sigma along the ray in scan units (default 0); depth: the scale of "
                    "sigma(z) = NOISE * 1.5 mm * z^2 (default 1)");
    cmd->add_option("--spikes", opt.p.spike_rate,
                    "Fraction of points made spikes (0..0.2; depth: 0..0.05)")
        ->capture_default_str();
    cmd->add_option("--spike-height", opt.p.spike_height, "Spike offset (0 = size/10)");
    cmd->add_flag("--platform", opt.p.platform, "Also scan the platform under the object");
    cmd->add_option("--broken-lines", opt.p.broken_lines, "Stray short lines appended");
    cmd->add_option("--width", opt.depth.width, "depth: pixels per row")->capture_default_str();
    cmd->add_option("--height", opt.depth.height, "depth: rows")->capture_default_str();
    cmd->add_option("--fov", opt.depth.fov_deg, "depth: horizontal field of view, degrees")
        ->capture_default_str();
    cmd->add_option("--noise-correlation", opt.depth.noise_correlation,
                    "depth: pixels over which neighbours share their range noise (0 = white)")
        ->capture_default_str();
    cmd->add_option("--quantization", opt.depth.quantization,
                    "depth: scale of the disparity steps q(z) = Q * 2.85 mm * z^2 (0 = none)")
        ->capture_default_str();
    cmd->add_option("--dropouts", opt.depth.dropouts,
                    "depth: fraction of the returns lost in blobs (0..0.5)")
        ->capture_default_str();
    cmd->add_flag("--no-shadow", opt.no_shadow, "depth: keep the pixels the projector misses");
    cmd->add_option("--seed", opt.p.seed, "Random seed, 0..2^64-1")
        ->check(CLI::Validator(
            [](const std::string& text)
            {
                // CLI11 would read "-1" as 2^64 - 1 and wrap what lies beyond.
                std::uint64_t v = 0;
                const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
                if (text.empty() || ec != std::errc() || end != text.data() + text.size())
                    return "must be an integer in [0, 18446744073709551615], not " +
                           (text.size() <= 40 ? text : excerpt(text, 40));
                return std::string();
            },
            "0..2^64-1"))
        ->capture_default_str();
    cmd->add_option("--truth", opt.truth, "Write the ground truth as JSON to this file");
    add_common_flags(*cmd, ctx, false);
    cmd->callback(
        [&ctx, o, cmd]
        {
            const std::string& out = o->out;
            const std::string& truth = o->truth;
            const std::string& mode = o->mode;
            const std::string& object = o->object;
            io::format_of(out);
            const bool depth = mode == "depth";
            // A flag of the other kind of scan would be silently ignored: refuse it instead.
            static constexpr std::array kScanFlags{
                "--object",       "--lines",    "--points-per-line", "--size",
                "--spike-height", "--platform", "--broken-lines"};
            static constexpr std::array kDepthFlags{
                "--width",     "--height",           "--fov", "--quantization", "--dropouts",
                "--no-shadow", "--noise-correlation"};
            for (const char* flag : depth ? std::span<const char* const>(kScanFlags)
                                          : std::span<const char* const>(kDepthFlags))
                if (cmd->count(flag) > 0)
                    throw CLI::ValidationError(
                        flag, depth ? "is for --mode rotating or translating, not depth"
                                    : "is for --mode depth only");
            pipeline::Synthesized result;
            std::string what;
            if (depth)
            {
                pipeline::DepthFrameParams& d = o->depth;
                if (cmd->count("--noise") > 0)
                    d.noise = o->p.noise;
                d.spike_rate = o->p.spike_rate;
                d.shadow = !o->no_shadow;
                d.seed = o->p.seed;
                check_given_flags(*cmd, d);
                result = named_as_flags(d, [&] { return pipeline::synthesize(d); });
                what = fmt::format("synthetic {}x{} depth frame of an office corner", d.width,
                                   d.height);
            }
            else
            {
                pipeline::SynthParams& p = o->p;
                p.mode = scan_mode_from_string(mode);
                p.object = pipeline::synth_object_from_string(object);
                check_given_flags(*cmd, p);
                result = named_as_flags(p, [&] { return pipeline::synthesize(p); });
                what = fmt::format("{} synthetic scan of a {}", mode, object);
            }
            io::CommitGroup outputs; // the scan and its truth together, or neither
            write_output(result.cloud, {}, out, {}, ctx);
            if (!truth.empty())
            {
                io::AtomicWriter w(truth);
                w.write(json_text(result.truth, 1) + "\n");
                w.commit();
            }
            outputs.commit();
            nlohmann::json j = counts(0, result.cloud.size(), 0, 0, result.ms);
            j["params"] = result.truth["params"];
            j["lines"] = result.cloud.line_count();
            finish(ctx, j,
                   fmt::format("{}: {}, {} points in {} {} ({:.0f} ms)\n", out, what,
                               result.cloud.size(), result.cloud.line_count(),
                               depth ? "rows" : "lines", result.ms));
        });
}

} // namespace colorsurf::cli
