// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/process.h"

#include "colorsurf/pipeline/steps/decimate.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace colorsurf::pipeline
{

namespace
{

std::string counts(std::size_t points, std::size_t faces)
{
    std::string text = std::to_string(points) + " points";
    if (faces > 0)
        text += ", " + std::to_string(faces) + " triangles";
    return text;
}

// The decimation settings of the levels of detail: the job's own decimate step's where it has
// one (its colors, its boundary rule), else the step's job defaults.
mesh::DecimateParams level_params(const JobParams& params)
{
    for (const StepConfig& c : params.steps)
        if (c.step->key == "decimate")
            return c.params.as<DecimateStepParams>().decimate;
    const Step& decimate = *find_step("decimate");
    return decimate.job_defaults().as<DecimateStepParams>().decimate;
}

} // namespace

nlohmann::json to_json(const LevelOfDetail& level)
{
    nlohmann::json j = {{"ratio", level.ratio},
                        {"output_points", level.state.cloud.size()},
                        {"output_faces", level.state.face_count()},
                        {"ms", level.ms}};
    if (!level.quality.is_null())
        j["quality"] = level.quality;
    return j;
}

ProcessResult process(const ScanCloud& input, const JobParams& params,
                      const ProcessOptions& options, const Progress* progress)
{
    ProcessResult out;
    // Levels of detail need the mesh the job ends with: refused before any work.
    if (!params.lods.empty() && !ends_with_mesh(params))
        throw InvalidInput("the pipeline's \"lod\" levels are made from the job's mesh, and the "
                           "job ends with none: switch the mesh step on (after the last step "
                           "that moves points), or leave \"lod\" out");
    const bool pictures = static_cast<bool>(options.picture);
    if (pictures && (options.picture_width <= 0 || options.picture_height <= 0))
        throw InvalidParameter("ProcessOptions: pictures of " +
                               std::to_string(options.picture_width) + " x " +
                               std::to_string(options.picture_height) + " pixels");
    const Camera camera = report_camera(input, std::max(options.picture_width, 1),
                                        std::max(options.picture_height, 1));
    out.report.camera = camera;
    double pictures_ms = 0.0;
    auto picture = [&](const ScanCloud& points, std::span<const Face> faces, std::string title)
    {
        auto [bytes, ms] = timed([&] { return options.picture(points, faces, camera); });
        pictures_ms += ms;
        return ReportPicture{std::move(title), counts(points.size(), faces.size()),
                             std::move(bytes)};
    };
    if (pictures)
        out.report.input_picture = picture(input, {}, "input");

    // The state each step left, for the next step's "before"; the comparison's scan is the last
    // point state before the first simplification or mesh (the cleaned scan).
    std::optional<ReportPicture> before = out.report.input_picture;
    std::optional<ScanCloud> cleaned;
    bool cleaned_final = false;
    std::size_t index = 0;
    const StepObserver observe = [&](const Step& step, const StepReport& r, const JobState& after)
    {
        const std::size_t at = index++;
        if (step.key == "simplify" || step.makes_mesh || after.has_mesh())
            cleaned_final = true;
        else if (options.comparison && !cleaned_final && after.cloud.line_count() >= 2)
            cleaned = after.cloud;
        if (!pictures || step.keeps_points)
            return;
        ReportPicture now = picture(after.cloud, after.face_span(), "after " + r.name);
        if (before)
            out.report.step_pictures.push_back(
                {at, ReportPicture{"before " + r.name, before->caption, before->picture}, now});
        before = std::move(now);
    };
    out.job = run_job(input, params, progress, observe);
    if (pictures)
        out.report.result_picture = before
                                        ? ReportPicture{"result", before->caption, before->picture}
                                        : picture(out.job.cloud, out.job.faces, "result");

    const TriMesh input_points = to_tri_mesh(input, {});
    if (options.quality && !out.job.cloud.empty())
    {
        report(progress, "quality", 0, 1);
        auto [quality, ms] = timed(
            [&]
            {
                return to_json(mesh::compare_surfaces(input_points,
                                                      to_tri_mesh(out.job.cloud, out.job.faces),
                                                      options.quality_compare, progress));
            });
        out.quality = std::move(quality);
        out.extras_ms["quality"] = ms;
    }
    if (!params.lods.empty())
    {
        report(progress, "levels of detail", 0, 1);
        std::vector<std::uint32_t> faces;
        for (const double ratio : params.lods)
            faces.push_back(static_cast<std::uint32_t>(
                std::ceil(ratio * static_cast<double>(out.job.faces.size()))));
        // The result lent to the chain and given back, not copied.
        JobState result{std::move(out.job.cloud), std::move(out.job.faces), {}};
        std::vector<DecimatedLevel> levels = decimate_levels(
            result, faces, level_params(params), options.quality ? &input_points : nullptr,
            options.quality_compare, progress);
        out.job.cloud = std::move(result.cloud);
        out.job.faces = std::move(*result.faces);
        std::size_t points_before = out.job.cloud.size(), faces_before = out.job.faces.size();
        for (std::size_t k = 0; k < levels.size(); ++k)
        {
            DecimatedLevel& level = levels[k];
            StepReport r;
            r.name = "level of detail " + std::to_string(k + 1);
            r.input_points = points_before;
            r.input_faces = faces_before;
            r.output_points = points_before = level.state.cloud.size();
            r.output_faces = faces_before = level.state.face_count();
            r.ms = level.ms;
            r.params = {{"ratio", params.lods[k]}};
            r.warnings = level.warnings;
            out.job.report.steps.push_back(std::move(r));
            LevelOfDetail lod{params.lods[k], std::move(level.state), level.ms,
                              level.compare ? to_json(*level.compare) : nlohmann::json(),
                              std::move(level.warnings)};
            out.lods.push_back(std::move(lod));
        }
    }
    if (options.comparison)
    {
        const ScanCloud& scan = cleaned ? *cleaned : input;
        // Without colors both simplifications are the same: nothing to compare.
        if (scan.line_count() >= 2 && scan.has_colors())
        {
            auto [columns, ms] = timed([&] { return compare_simplifications(scan, {}, progress); });
            out.report.comparison = std::move(columns);
            out.extras_ms["comparison"] = ms;
            if (pictures)
                for (const ComparedSimplification& c : out.report.comparison)
                    out.report.comparison_pictures.push_back(
                        picture(c.state.cloud, c.state.face_span(), c.name));
        }
    }
    if (pictures)
        out.extras_ms["pictures"] = pictures_ms;
    return out;
}

} // namespace colorsurf::pipeline
