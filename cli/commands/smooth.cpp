// SPDX-License-Identifier: MIT
// colorsurf smooth IN OUT: scan-line smoothing, positions only (SPEC §4).
#include "colorsurf/scan/smooth.h"

#include "../common.h"
#include "colorsurf/pipeline/pipeline.h"

#include <cstdlib>
#include <map>
#include <memory>

namespace colorsurf::cli
{

void add_smooth(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand("smooth", "Smooth along scan lines (median, mean, gaussian)");
    struct Options
    {
        std::string in, out;
        scan::SmoothParams p;
        bool no_anti_shrink = false;
    };
    auto o = std::make_shared<Options>();
    const std::map<std::string, scan::SmoothFilter> filters{
        {"median", scan::SmoothFilter::Median},
        {"mean", scan::SmoothFilter::Mean},
        {"gaussian", scan::SmoothFilter::Gaussian}};
    cmd->add_option("IN", o->in, "Input scan")->required();
    cmd->add_option("OUT", o->out, "Output scan")->required();
    cmd->add_option("--filter", o->p.filter, "median, mean or gaussian")
        ->transform(CLI::CheckedTransformer(filters, CLI::ignore_case))
        ->default_str("gaussian");
    cmd->add_option("--window", o->p.window, "Odd window length, points")
        ->check(CLI::Validator(
            [](const std::string& v)
            {
                const long w = std::strtol(v.c_str(), nullptr, 10);
                return w >= 3 && w % 2 == 1 ? std::string() : "must be odd and >= 3";
            },
            "odd, >= 3"))
        ->capture_default_str();
    cmd->add_option("--iterations", o->p.iterations, "Passes")
        ->check(CLI::Range(1u, 1000u))
        ->capture_default_str();
    cmd->add_option("--sigma", o->p.sigma, "Gaussian sigma in samples (default window/4)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("--no-anti-shrink", o->no_anti_shrink, "Gaussian without the Taubin mu step");
    cmd->add_option("--lambda", o->p.lambda, "Taubin lambda")->capture_default_str();
    cmd->add_option("--mu", o->p.mu, "Taubin mu (< -lambda)")->capture_default_str();
    cmd->add_option("--max-gap", o->p.max_gap,
                    "Also split lines at jumps longer than this (default: only at line breaks: "
                    "missing samples, jumps over the local spacing)")
        ->check(CLI::NonNegativeNumber);
    add_common_flags(*cmd, ctx, true);
    cmd->callback(
        [&ctx, o]
        {
            o->p.anti_shrink = !o->no_anti_shrink;
            run_scan_step(ctx, "smooth", o->in, o->out,
                          [&](const ScanCloud& cloud)
                          {
                              StepOutput s;
                              s.cloud = cloud;
                              const ProgressBar bar(ctx);
                              auto [used, ms] = pipeline::timed(
                                  [&] { return scan::smooth_lines(s.cloud, o->p, bar.get()); });
                              s.ms = ms;
                              const char* names[] = {"median", "mean", "gaussian"};
                              s.params = {{"filter", names[static_cast<int>(used.filter)]},
                                          {"window", used.window},
                                          {"iterations", used.iterations},
                                          {"sigma", used.sigma},
                                          {"anti_shrink", used.anti_shrink},
                                          {"lambda", used.lambda},
                                          {"mu", used.mu},
                                          {"max_gap", used.max_gap}};
                              return s;
                          });
        });
}

} // namespace colorsurf::cli
