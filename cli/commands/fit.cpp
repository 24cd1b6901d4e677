// SPDX-License-Identifier: MIT
// colorsurf fit IN OUT: the registered "fit" step (B-spline curves or a surface, SPEC §6) with
// --curve LINE | --all-lines | --surface, an IGES/DXF OUT for the B-splines or any other
// format for the fits evaluated, and --report: thesis Table 4.1 (error against CPN).
#include "colorsurf/pipeline/steps/fit.h"

#include "../common.h"
#include "colorsurf/io/io.h"
#include "colorsurf/pipeline/pipeline.h"

#include <fmt/format.h>
#include <memory>

namespace colorsurf::cli
{

void add_fit(CLI::App& app, Context& ctx)
{
    struct Options
    {
        std::int64_t curve = -1;
        bool all_lines = false, surface = false, report = false;
    };
    auto o = std::make_shared<Options>();
    StepCommandHooks hooks;
    hooks.flags = [o](CLI::App& cmd)
    {
        auto* curve =
            cmd.add_option("--curve", o->curve, "Fit the curve of scan line LINE (from 0)")
                ->check(CLI::Range(std::int64_t(0), std::int64_t(4e9)));
        auto* all = cmd.add_flag("--all-lines", o->all_lines, "Fit a curve to every scan line");
        auto* surface =
            cmd.add_flag("--surface", o->surface, "Fit one surface over the scan (the default)");
        curve->excludes(all)->excludes(surface);
        all->excludes(surface);
        cmd.add_flag("--report", o->report,
                     "Also print the error at 10..90 % control points (thesis Table 4.1)");
    };
    hooks.adjust = [o](pipeline::StepParams& params)
    {
        auto& p = params.as<pipeline::FitStepParams>();
        if (o->curve >= 0)
        {
            p.target = pipeline::FitTarget::Curve;
            p.line = std::uint32_t(o->curve);
        }
        else if (o->all_lines)
            p.target = pipeline::FitTarget::AllLines;
        else if (o->surface)
            p.target = pipeline::FitTarget::Surface;
    };
    hooks.keep_input = [o] { return o->report; };
    hooks.write = [o, &ctx](pipeline::JobState& state, const pipeline::StepParams& params,
                            const pipeline::JobState& before, const std::string& in,
                            const std::string& out, nlohmann::json& j, std::string& text)
    {
        const pipeline::Fitted& f = *state.fitted;
        const io::FormatInfo& format = io::format_info(io::format_of(out));
        if (format.curves || format.surfaces)
        {
            const ScanCloud none;
            write_output(io::GeometryView(none, {}, f.curves, f.surfaces), out, in, ctx);
        }
        else
            write_output(to_scan_cloud(f.sampled), f.sampled.faces, out, in, ctx);
        const std::size_t grid = f.sampled.faces.size();
        text = fmt::format("fit: {} points in {} lines -> {} ({} control points), mean error "
                           "{:.4g}, max {:.4g} ({:.1f} ms) -> {}\n",
                           j.value("input_points", 0), state.cloud.line_count(),
                           f.surfaces.empty() ? fmt::format("{} curves", f.curves.size())
                                              : fmt::format("1 surface ({} triangles as "
                                                            "evaluated)",
                                                            grid),
                           j.value("control_points", 0), j.value("mean_error", 0.0),
                           j.value("max_error", 0.0), j.value("ms", 0.0), out);
        if (!o->report)
            return;
        const std::vector<double> percents = {10, 20, 30, 40, 50, 60, 70, 80, 90};
        const std::vector<pipeline::CpnRow> rows =
            pipeline::cpn_table(before.cloud, params.as<pipeline::FitStepParams>(), percents);
        nlohmann::json table = nlohmann::json::array();
        text += "  CPN %  control points   mean error    max error      ms\n";
        for (const pipeline::CpnRow& r : rows)
        {
            table.push_back({{"control_points_percent", r.control_points},
                             {"control_points", r.control_count},
                             {"mean_error", r.mean_error},
                             {"max_error", r.max_error},
                             {"ms", r.ms}});
            text += fmt::format("  {:5.0f}  {:14}  {:11.6g}  {:11.6g}  {:6.1f}\n", r.control_points,
                                r.control_count, r.mean_error, r.max_error, r.ms);
        }
        j["cpn_table"] = std::move(table);
    };
    add_step_command(app, ctx, *pipeline::find_step("fit"), std::move(hooks));
}

} // namespace colorsurf::cli
