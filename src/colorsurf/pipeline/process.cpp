// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/process.h"

#include "colorsurf/core/line_breaks.h"
#include "colorsurf/pipeline/steps/decimate.h"

#include <cmath>
#include <optional>

namespace colorsurf::pipeline
{

namespace
{

std::string counts(const JobState& state)
{
    std::string text = std::to_string(state.cloud.size()) + " points";
    if (state.has_mesh())
        text += ", " + std::to_string(state.face_count()) + " triangles";
    return text;
}

} // namespace

ProcessResult process(const ScanCloud& input, const JobParams& params,
                      const ProcessOptions& options, const Progress* progress)
{
    ProcessResult out;
    // Levels of detail need the mesh the job ends with: refused before any work.
    if (!params.lods.empty() && !ends_with_mesh(params))
        throw InvalidInput("the pipeline's \"lod\" levels are made from the job's mesh, and the "
                           "job ends with none: switch the mesh step on (after the last step "
                           "that moves points), or leave \"lod\" out");
    const Camera camera = report_camera(input, options.picture_width, options.picture_height);
    auto picture = [&](const JobState& state, std::string title, std::string caption)
    {
        return ReportPicture{std::move(title), std::move(caption),
                             options.picture(state.cloud,
                                             state.faces ? std::span<const Face>(*state.faces)
                                                         : std::span<const Face>(),
                                             camera)};
    };
    const bool pictures = static_cast<bool>(options.picture);
    out.report.camera = camera;
    const JobState input_state{input, {}, {}};
    if (pictures)
        out.report.input_picture = picture(input_state, "input", counts(input_state));

    // The state each step left, for the next step's "before" and the comparison's scan.
    std::optional<ReportPicture> before = out.report.input_picture;
    std::optional<ScanCloud> cleaned;
    std::size_t index = 0;
    const StepObserver observe = [&](const Step& step, const StepReport& r, const JobState& after)
    {
        const std::size_t at = index++;
        // The comparison's scan: the last point state before a mesh is made.
        if (options.comparison && !after.has_mesh() && after.cloud.line_count() >= 2)
            cleaned = after.cloud;
        if (!pictures || step.keeps_points)
            return;
        ReportPicture now = picture(after, "after " + r.name, counts(after));
        if (before)
            out.report.step_pictures.push_back(
                {at, ReportPicture{"before " + r.name, before->caption, before->picture}, now});
        before = std::move(now);
    };
    out.job = run_job(input, params, progress, observe);
    const JobState result{out.job.cloud,
                          out.job.faces.empty() ? std::nullopt
                                                : std::optional<std::vector<Face>>(out.job.faces),
                          {}};
    if (pictures)
        out.report.result_picture = before
                                        ? ReportPicture{"result", before->caption, before->picture}
                                        : picture(result, "result", counts(result));

    if (options.quality && !out.job.cloud.empty())
    {
        report(progress, "quality", 0, 1);
        out.quality = to_json(mesh::compare_surfaces(
            to_tri_mesh(input, {}), to_tri_mesh(out.job.cloud, out.job.faces), {}, progress));
    }
    if (!params.lods.empty())
    {
        // The job's own decimation settings where it has a decimate step (its colors, its
        // boundary rule), the level's count instead of its targets.
        mesh::DecimateParams dp;
        for (const StepConfig& c : params.steps)
            if (c.step->key == "decimate")
                dp = c.params.as<DecimateStepParams>().decimate;
        dp.ratio = dp.max_error = 0.0;
        JobState level = result;
        const TriMesh points = to_tri_mesh(input, {});
        for (const double ratio : params.lods)
        {
            report(progress, "level of detail", out.lods.size(), params.lods.size());
            dp.faces = static_cast<std::uint32_t>(
                std::ceil(ratio * static_cast<double>(result.face_count())));
            dp.viewpoint = scan_viewpoint(level);
            LevelOfDetail lod;
            lod.ratio = ratio;
            auto [warnings, ms] = timed(
                [&]
                {
                    TriMesh m = lend_mesh(level);
                    DecimateReport d = decimate_against(m, m, dp, progress, false);
                    return_mesh(level, std::move(m), d.result.kept);
                    return std::move(d.warnings);
                });
            lod.ms = ms;
            lod.warnings = std::move(warnings);
            if (options.quality)
                lod.quality =
                    to_json(mesh::compare_surfaces(points, to_tri_mesh(level.cloud, *level.faces),
                                                   options.quality_compare, progress));
            lod.state = level;
            out.lods.push_back(std::move(lod));
        }
    }
    if (options.comparison)
    {
        const ScanCloud& scan = cleaned ? *cleaned : input;
        if (scan.line_count() >= 2)
        {
            out.report.comparison = compare_simplifications(scan, {}, progress);
            if (pictures)
                for (const ComparedSimplification& c : out.report.comparison)
                    out.report.comparison_pictures.push_back(
                        picture(c.state, c.name, counts(c.state)));
        }
    }
    return out;
}

} // namespace colorsurf::pipeline
