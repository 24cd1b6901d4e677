// SPDX-License-Identifier: MIT
// colorsurf process [IN]: the whole chapter-6 job; with no input, on the built-in sample scan.
#include "colorsurf/pipeline/process.h"

#include "../common.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/gltf.h"
#include "colorsurf/io/image.h"
#include "colorsurf/io/io.h"
#include "colorsurf/pipeline/job_file.h"
#include "colorsurf/pipeline/pipeline.h"
#include "colorsurf/pipeline/synth.h"
#ifdef COLORSURF_WITH_RENDER
#include "colorsurf/render/offscreen.h"
#endif

#include <algorithm>
#include <deque>
#include <fmt/format.h>
#include <memory>
#include <optional>

namespace colorsurf::cli
{

namespace
{

pipeline::StepReport step(std::string name, std::size_t in, std::size_t out, double ms)
{
    pipeline::StepReport s;
    s.name = std::move(name);
    s.input_points = in;
    s.output_points = out;
    s.ms = ms;
    return s;
}

// The mesh formats of "ply,glb,stl" (or a pipeline file's "export"), as ".ext", each once;
// `what` names where they came from in errors.
std::vector<std::string> mesh_formats(const std::vector<std::string>& names,
                                      const std::string& what)
{
    std::vector<std::string> formats;
    for (std::string ext : names)
    {
        if (ext.empty())
            continue;
        if (ext.front() != '.')
            ext.insert(ext.begin(), '.');
        io::Format f{};
        try
        {
            f = io::format_of("x" + ext); // names the supported ones
        }
        catch (const Error& e)
        {
            throw InvalidInput(what + ": " + e.what());
        }
        if (!io::has_faces(f))
            throw InvalidInput(what + ": " + ext + " holds no mesh");
        if (std::find(formats.begin(), formats.end(), ext) == formats.end())
            formats.push_back(ext);
    }
    if (formats.empty())
        throw InvalidInput(what + ": names no format");
    return formats;
}

std::vector<std::string> split_commas(const std::string& text)
{
    std::vector<std::string> out;
    for (std::size_t at = 0; at <= text.size();)
    {
        const std::size_t comma = std::min(text.find(',', at), text.size());
        out.push_back(text.substr(at, comma - at));
        at = comma + 1;
    }
    return out;
}

// The front's renderer for the report's pictures: render/ offscreen, when this build and this
// machine have it; `reason` says why not otherwise.
pipeline::PictureMaker picture_maker([[maybe_unused]] std::string& reason)
{
#ifdef COLORSURF_WITH_RENDER
    std::shared_ptr<render::OffscreenRenderer> renderer;
    try
    {
        renderer = std::make_shared<render::OffscreenRenderer>();
    }
    catch (const Error& e)
    {
        reason = std::string("no offscreen OpenGL on this machine (") + e.what() + ")";
        return {};
    }
    return [renderer](const ScanCloud& points, std::span<const Face> faces, const Camera& camera)
    {
        const render::SceneData data = render::scene_data(points, faces);
        render::DrawSettings settings = render::default_settings(data);
        if (faces.empty())
            settings.point_size = 2;
        const render::Picture p = renderer->render(data, camera, settings);
        return pipeline::EncodedPicture{"image/jpeg", io::encode_image(p.image, "jpg")};
    };
#else
    reason = "this colorsurf was built without render/ (OpenGL and EGL)";
    return {};
#endif
}

} // namespace

void add_process(CLI::App& app, Context& ctx)
{
    auto* cmd =
        app.add_subcommand("process", "Run the whole workflow (no IN: the built-in sample)");
    struct Options
    {
        std::string in, outdir = "out", pipeline, formats = "ply,glb,stl", chain = "budget";
        bool no_pictures = false, no_comparison = false, no_quality = false;
        // The face budget: decimate's count and ratio targets as flags (their keys, help and
        // limits from the step's fields).
        pipeline::StepParams budget = pipeline::find_step("decimate")->job_defaults();
        std::vector<ParamField> budget_fields;
        std::deque<std::string> choices;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("IN", o->in, "Input scan (default: synthesize the built-in sample)");
    cmd->add_option("-o,--output-dir", o->outdir, "Directory for the outputs")
        ->capture_default_str();
    cmd->add_option("--pipeline", o->pipeline,
                    "JSON file choosing the steps and their parameters (see docs/PIPELINE.md)");
    for (const ParamField& f : o->budget.fields())
        if (f.info.target && (f.info.key == "faces" || f.info.key == "ratio"))
            o->budget_fields.push_back(f);
    add_param_flags(*cmd, o->budget_fields, o->choices); // --faces, --ratio
    cmd->add_option("--chain", o->chain,
                    "The steps before the pipeline file: budget (every point meshed, then "
                    "decimated to --faces/--ratio) or thesis (smooth, chord simplification, "
                    "mesh, mesh smoothing: SPEC 12)")
        ->check(CLI::IsMember({"budget", "thesis"}))
        ->capture_default_str();
    cmd->add_option("--formats", o->formats,
                    "Mesh formats to write, comma-separated extensions: ply, glb, gltf, obj, stl, "
                    "off, wrl, igs, dxf (OUTDIR/<name>_processed.<ext> each; default: the "
                    "pipeline file's \"export\", else ply,glb,stl)")
        ->capture_default_str();
    cmd->add_flag("--no-pictures", o->no_pictures,
                  "No pictures in report.html (for machines without any OpenGL)");
    cmd->add_flag("--no-comparison", o->no_comparison,
                  "Leave out the Fig 6.9 comparison (plain vs color-boundary simplification)");
    cmd->add_flag("--no-quality", o->no_quality,
                  "Do not measure the result against the input scan (report.json's quality)");
    add_common_flags(*cmd, ctx, false);
    cmd->callback(
        [&ctx, o, cmd]
        {
            if (cmd->count("--faces") > 0 && cmd->count("--ratio") > 0)
                throw CLI::ValidationError("--faces", "give --faces or --ratio, not both");
            std::vector<std::string> formats;
            if (cmd->count("--formats") > 0)
                try
                {
                    formats = mesh_formats(split_commas(o->formats), "--formats");
                }
                catch (const InvalidInput& e)
                {
                    throw CLI::ValidationError("--formats", e.what());
                }
            const std::string &in = o->in, &outdir = o->outdir;
            pipeline::JobParams job_params =
                o->chain == "thesis" ? pipeline::thesis_job() : pipeline::JobParams{};
            if (!o->pipeline.empty())
            {
                const io::MappedFile file(o->pipeline);
                job_params = pipeline::parse_job_params(file.data(), o->pipeline, job_params);
            }
            if (formats.empty())
                formats = job_params.exports.empty()
                              ? mesh_formats(split_commas(o->formats), "--formats")
                              : mesh_formats(job_params.exports, o->pipeline + ": export");
            auto typed = [&](const ParamInfo& info)
            {
                return std::any_of(o->budget_fields.begin(), o->budget_fields.end(),
                                   [&](const ParamField& f) { return f.info.key == info.key; }) &&
                       cmd->count(flag_of(info)) > 0;
            };
            if (std::any_of(o->budget_fields.begin(), o->budget_fields.end(),
                            [&](const ParamField& f) { return typed(f.info); }))
            {
                // The budget typed wins over every target of the file or the defaults.
                if (std::none_of(job_params.steps.begin(), job_params.steps.end(),
                                 [](const pipeline::StepConfig& c)
                                 { return c.step->key == "decimate"; }))
                    throw CLI::ValidationError(cmd->count("--faces") > 0 ? "--faces" : "--ratio",
                                               "the pipeline file lists no decimate step to "
                                               "take the budget");
                pipeline::StepConfig& d = job_params.step("decimate");
                d.enabled = d.chosen = true;
                const std::vector<ParamField> fields = d.params.fields();
                for (const ParamField& from : o->budget_fields)
                    if (typed(from.info))
                        for (const ParamField& to : fields)
                            if (to.info.key == from.info.key)
                                assign_field(from, to);
                drop_default_targets(fields, typed);
            }
            const std::filesystem::path dir(outdir);
            pipeline::Report report;
            std::filesystem::path input = in;
            io::Geometry geometry;
            // A given input is read and checked before anything is written: a job that cannot
            // finish leaves no output directory, mesh or report behind.
            std::optional<pipeline::SynthTruth> sample; // the built-in sample's, when it runs
            const pipeline::SynthParams sample_params = pipeline::sample_scan_params();
            if (!input.empty())
            {
                auto [g, rms] = pipeline::timed([&] { return read_input(input, ctx); });
                require_points(g, input);
                report.steps.push_back(step("read", 0, g.points.size(), rms));
                report.steps.back().extra = {{"lines", g.points.line_count()},
                                             {"file", input.string()}};
                geometry = std::move(g);
            }
            else
            {
                // The built-in sample, written with the other outputs (sample.asc and its truth).
                auto [made, ms] = pipeline::timed([] { return pipeline::sample_scan(); });
                report.steps.push_back(step("synthesize", 0, made.cloud.size(), ms));
                report.steps.back().params = pipeline::to_json(sample_params, made.truth)["params"];
                input = dir / "sample.asc";
                geometry.points = std::move(made.cloud);
                sample = std::move(made.truth);
            }
            // The sensor pose of a cloud without lines from the file (PCD VIEWPOINT) is the
            // organize step's unless the pipeline gave one: then the job organizes it (route_job).
            // A sensor looks along its +z (PCL's and PCD's convention), turned by the file's
            // orientation.
            if (geometry.viewpoint && pipeline::lacks_lines(geometry.points))
                pipeline::set_sensor_pose(job_params, geometry.viewpoint->origin,
                                          geometry.viewpoint->orientation * Vec3d::UnitZ());
            pipeline::check_job(geometry.points, job_params);
            if (!geometry.faces.empty())
                ctx.diagnostics.warn(input.string() + ": " + std::to_string(geometry.faces.size()) +
                                     " faces dropped (the job starts from scan points)");

            pipeline::ProcessOptions options;
            std::string no_pictures = o->no_pictures ? "--no-pictures" : "";
            if (!o->no_pictures)
                options.picture = picture_maker(no_pictures);
            if (!no_pictures.empty() && !o->no_pictures)
                ctx.diagnostics.warn("report.html without pictures: " + no_pictures);
            options.quality = !o->no_quality;
            options.comparison = !o->no_comparison;
            pipeline::ProcessResult processed = [&]
            {
                ProgressBar bar(ctx);
                try
                {
                    return pipeline::process(geometry.points, job_params, options, bar.get());
                }
                catch (const InvalidParameter& e)
                {
                    // A value of the pipeline file (named "step.key"): the file is the bad
                    // input, exit 2, as its values out of limits are.
                    throw InvalidInput(e.what());
                }
            }();
            pipeline::JobResult& job = processed.job;
            for (const std::string& w : job.route.warnings)
                ctx.diagnostics.warn(w);
            const std::size_t first_step = report.steps.size();
            for (auto& s : job.report.steps)
            {
                for (const auto& w : s.warnings)
                    ctx.diagnostics.warn(s.name + ": " + w);
                report.steps.push_back(std::move(s));
            }

            // Every output is committed together: a failed write or Ctrl-C leaves the previous
            // set (or nothing), never a new mesh beside an old report.
            std::filesystem::create_directories(outdir); // only once the job has succeeded
            io::CommitGroup outputs;
            if (sample)
            {
                const ScanCloud& cloud = geometry.points; // the job's input, as it ran
                auto [ok, wms] = pipeline::timed(
                    [&]
                    {
                        write_output(cloud, {}, input, {}, ctx);
                        return true;
                    });
                report.steps.insert(report.steps.begin() + 1,
                                    step("write asc", cloud.size(), cloud.size(), wms));
                io::AtomicWriter truth(dir / "sample_truth.json");
                truth.write(json_text(pipeline::to_json(sample_params, *sample), 1) + "\n");
                truth.commit();
            }
            const ScanCloud& cloud = job.cloud;
            std::string meshes;
            nlohmann::json lods = nlohmann::json::array();
            for (const pipeline::LevelOfDetail& lod : processed.lods)
            {
                lods.push_back(pipeline::to_json(lod));
                lods.back()["files"] = nlohmann::json::array();
            }
            for (const std::string& ext : formats)
            {
                const auto path = dir / (input.stem().string() + "_processed" + ext);
                const io::Format format = io::format_of(path);
                // glTF holds the levels as nodes of the one file (as `decimate --lod` writes
                // them); every other format a file per level.
                const bool nodes = !processed.lods.empty() &&
                                   (format == io::Format::Glb || format == io::Format::Gltf);
                auto [ok, pms] = pipeline::timed(
                    [&]
                    {
                        std::vector<io::GltfMesh> levels{{cloud, job.faces, "lod0"}};
                        for (std::size_t k = 0; k < processed.lods.size(); ++k)
                        {
                            const pipeline::JobState& level = processed.lods[k].state;
                            const auto at = nodes ? path : level_path(path, k + 1);
                            if (nodes)
                                levels.push_back(
                                    {level.cloud, *level.faces, "lod" + std::to_string(k + 1)});
                            else
                                write_output(level.cloud, *level.faces, at, input, ctx);
                            lods[k]["files"].push_back(at.string());
                        }
                        if (nodes)
                            write_gltf_levels(levels, path, input, ctx);
                        else
                            write_output(cloud, job.faces, path, input, ctx);
                        return true;
                    });
                report.steps.push_back(
                    step("write " + ext.substr(1), cloud.size(), cloud.size(), pms));
                report.steps.back().input_faces = report.steps.back().output_faces =
                    job.faces.size();
                report.steps.back().extra = {{"file", path.string()}};
                if (!processed.lods.empty())
                    report.steps.back().extra["levels"] = processed.lods.size();
                meshes += (meshes.empty() ? "" : ", ") + path.string();
            }
            std::string fitted_file;
            if (job.fitted)
            {
                // The fit step's B-splines, as CAD takes them.
                const auto igs = dir / (input.stem().string() + "_fit.igs");
                const ScanCloud none;
                auto [done, fms] = pipeline::timed(
                    [&]
                    {
                        write_output(
                            io::GeometryView(none, {}, job.fitted->curves, job.fitted->surfaces),
                            igs, input, ctx);
                        return true;
                    });
                report.steps.push_back(step("write igs", cloud.size(), cloud.size(), fms));
                report.steps.back().extra = {{"file", igs.string()},
                                             {"curves", job.fitted->curves.size()},
                                             {"surfaces", job.fitted->surfaces.size()}};
                fitted_file = ", " + igs.string();
            }

            nlohmann::json j = pipeline::to_json(report);
            j["input_points"] = geometry.points.size(); // of the job, not of its first step
            // The formats written, so that the pipeline reproduces the run (--formats too).
            job_params.exports.clear();
            for (const std::string& ext : formats)
                job_params.exports.push_back(ext.substr(1));
            j["pipeline"] = pipeline::to_json(job_params);
            j["route"] = pipeline::to_json(job.route);
            if (!processed.quality.is_null())
                j["quality"] = processed.quality;
            j["extras_ms"] = processed.extras_ms;
            if (!processed.report.comparison.empty())
                j["comparison"] = pipeline::to_json(processed.report.comparison);
            if (!processed.lods.empty())
                j["lod"] = std::move(lods);
            {
                io::AtomicWriter w(dir / "report.json");
                w.write(json_text(j) + "\n");
                w.commit();
            }
            {
                pipeline::HtmlReportInput& html = processed.report;
                html.title = "colorsurf process: " + input.filename().string();
                html.report = j;
                for (pipeline::StepPictures& p : html.step_pictures)
                    p.step += first_step + (sample ? 1 : 0);
                html.result = &job.cloud;
                html.result_faces = job.faces;
                html.no_pictures_reason = no_pictures;
                io::AtomicWriter w(dir / "report.html");
                w.write(pipeline::report_html(html));
                w.commit();
            }
            outputs.commit();
            std::string text =
                fmt::format("colorsurf process: {} -> {}/\n", input.string(), outdir);
            text += fmt::format("  {:<20} {:>10} {:>10} {:>10} {:>10}\n", "step", "in", "out",
                                "faces", "ms");
            for (const auto& s : report.steps)
                text += fmt::format("  {:<20} {:>10} {:>10} {:>10} {:>10.1f}\n", s.name,
                                    s.input_points, s.output_points, s.output_faces, s.ms);
            if (job.route.route != "scan lines")
                text += fmt::format("  route: {}: {}\n", job.route.route, job.route.reason);
            if (!processed.quality.is_null() && processed.quality.contains("color_error") &&
                processed.quality["color_error"].is_object())
                text += fmt::format(
                    "  against the input: mean distance {:.4g}, Hausdorff {:.4g}, color error "
                    "{:.3g}\n",
                    processed.quality["mean_distance"].get<double>(),
                    processed.quality["hausdorff"].get<double>(),
                    processed.quality["color_error"]["mean"].get<double>());
            text += fmt::format("  {}, {}; outputs: {}{}, {}/report.json, {}/report.html\n",
                                job.faces.empty() ? counted(cloud.line_count(), "scan line")
                                                  : counted(cloud.size(), "point"),
                                counted(job.faces.size(), "triangle"), meshes, fitted_file, outdir,
                                outdir);
            finish(ctx, j, text);
        });
}

} // namespace colorsurf::cli
