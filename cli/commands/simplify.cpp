// SPDX-License-Identifier: MIT
// colorsurf simplify IN OUT: the five scan-line simplifiers and the voxel downsample, keeping
// color boundaries (SPEC §5).
#include "colorsurf/scan/simplify.h"

#include "../common.h"
#include "colorsurf/pipeline/pipeline.h"
#include "colorsurf/scan/spacing.h"

#include <map>
#include <memory>

namespace colorsurf::cli
{

void add_simplify(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "simplify",
        "Simplify scan lines (factor, spatial, height, chord, grid) or a cloud (voxel)");
    struct Options
    {
        std::string in, out, method = "chord";
        std::uint32_t n = 2;
        double distance = 0, step = 0, tolerance = 0, cell = 0, voxel = 0;
        bool grid_plain = false, no_color_boundary = false;
        scan::ColorBoundaryParams color;
    };
    auto o = std::make_shared<Options>();
    const std::map<std::string, scan::ColorMetric> metrics{
        {"l1", scan::ColorMetric::L1},
        {"l2", scan::ColorMetric::L2},
        {"deltae76", scan::ColorMetric::DeltaE76}};
    cmd->add_option("IN", o->in, "Input scan")->required();
    cmd->add_option("OUT", o->out, "Output scan")->required();
    cmd->add_option("--method", o->method, "factor, spatial, height, chord, grid or voxel")
        ->check(CLI::IsMember({"factor", "spatial", "height", "chord", "grid", "voxel"}))
        ->capture_default_str();
    cmd->add_option("--n", o->n, "factor: keep every n-th point")
        ->check(CLI::Range(2u, 1u << 30))
        ->capture_default_str();
    cmd->add_option("--distance", o->distance, "spatial: least distance (default 3 x spacing)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--step", o->step, "height: step T (default 3 x spacing)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--tolerance", o->tolerance,
                    "chord: tolerance S (default per point: 0.5 x the local spacing, at least "
                    "2.5 x the line's noise there)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--cell", o->cell, "grid: longest cell T (default 4 x spacing)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("--grid-plain", o->grid_plain, "grid: average cells (colors averaged)");
    cmd->add_option("--voxel", o->voxel, "voxel: voxel edge (default 3 x spacing)")
        ->check(CLI::NonNegativeNumber);
    auto* tau_opt = cmd->add_option("--color-boundary", o->color.threshold,
                                    "Color-boundary threshold tau (default per metric; L1: 75)")
                        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("--no-color-boundary", o->no_color_boundary, "Do not keep color boundaries")
        ->excludes(tau_opt);
    cmd->add_option("--color-metric", o->color.metric, "l1, l2 or deltae76")
        ->transform(CLI::CheckedTransformer(metrics, CLI::ignore_case))
        ->default_str("l1");
    cmd->add_flag("--across-lines", o->color.across_lines, "Also find boundaries between lines");
    add_common_flags(*cmd, ctx, true);
    cmd->callback(
        [&ctx, o]
        {
            o->color.enabled = !o->no_color_boundary;
            run_scan_step(
                ctx, "simplify", o->in, o->out,
                [&](const ScanCloud& cloud)
                {
                    StepOutput s;
                    const auto& m = o->method;
                    const ProgressBar bar(ctx);
                    const Progress* progress = bar.get();
                    const auto [ms_cloud, ms] = pipeline::timed(
                        [&]
                        {
                            if (m == "factor")
                                return select_points(cloud, scan::simplify_factor(
                                                                cloud, {o->n, o->color}, progress));
                            if (m == "spatial")
                                return select_points(
                                    cloud, scan::simplify_spatial(cloud, {o->distance, o->color},
                                                                  progress));
                            if (m == "height")
                                return scan::simplify_height(cloud, {o->step, o->color}, progress)
                                    .cloud;
                            if (m == "chord")
                                return select_points(
                                    cloud, scan::simplify_chord(cloud, {o->tolerance, o->color},
                                                                progress));
                            if (m == "grid")
                                return scan::simplify_grid(
                                    cloud, {o->cell, !o->grid_plain, o->color}, progress);
                            return select_points(
                                cloud, scan::downsample_voxel(cloud, {o->voxel}, progress));
                        });
                    s.cloud = ms_cloud;
                    s.ms = ms;
                    const char* metric_names[] = {"l1", "l2", "deltae76"};
                    const double tau = o->color.threshold > 0
                                           ? o->color.threshold
                                           : scan::default_threshold(o->color.metric);
                    s.params = {{"method", m},
                                {"spacing", scan::median_spacing(cloud)},
                                {"color_boundary", o->color.enabled},
                                {"color_metric", metric_names[static_cast<int>(o->color.metric)]},
                                {"tau", tau},
                                {"across_lines", o->color.across_lines}};
                    if (m == "factor")
                        s.params["n"] = o->n;
                    else if (m == "spatial")
                        s.params["distance"] =
                            scan::resolve_scale(o->distance, scan::kSpatialSpacingFactor, cloud);
                    else if (m == "height")
                        s.params["step"] =
                            scan::resolve_scale(o->step, scan::kHeightSpacingFactor, cloud);
                    else if (m == "chord")
                        s.params.update({{"tolerance", o->tolerance}, // 0: derived per point
                                         {"tolerance_per_point", o->tolerance == 0.0}});
                    else if (m == "grid")
                        s.params.update({{"cell", scan::resolve_scale(
                                                      o->cell, scan::kGridSpacingFactor, cloud)},
                                         {"color_mode", !o->grid_plain}});
                    else
                        s.params["voxel"] =
                            scan::resolve_scale(o->voxel, scan::kVoxelSpacingFactor, cloud);
                    return s;
                });
        });
}

} // namespace colorsurf::cli
