// SPDX-License-Identifier: MIT
// Step "decimate": QEM edge collapses of the job's mesh with colors in the quadrics (SPEC §10),
// and how far the result moved from its input (Hausdorff, mean distance, color error). The job's
// way to its face budget: it meshes every point and decimates (issue 26).
#include "colorsurf/mesh/decimate.h"

#include "colorsurf/core/line_breaks.h"
#include "colorsurf/mesh/metrics.h"
#include "colorsurf/pipeline/report.h"
#include "colorsurf/pipeline/steps/decimate.h"
#include "colorsurf/pipeline/steps/steps.h"

#include <chrono>

namespace colorsurf::pipeline
{

DecimateReport decimate_against(TriMesh& mesh, const TriMesh& reference,
                                const mesh::DecimateParams& params, const Progress* progress,
                                bool quality)
{
    DecimateReport d;
    d.result = mesh::decimate(mesh, params, progress);
    if (quality && mesh.vertex_count() > 0 && reference.vertex_count() > 0)
        d.compare = mesh::compare_surfaces(reference, mesh, {}, progress);
    const mesh::DecimateStats& s = d.result.stats;
    if (params.color == mesh::DecimateColor::Quadric && params.tau != 0.0)
        d.warnings.push_back("the color-boundary threshold applies with the mean color only: "
                             "the color quadrics keep color edges themselves");
    if (s.kept_faces > 0)
        d.warnings.push_back(std::to_string(s.kept_faces) +
                             " faces on non-manifold edges kept as they are");
    if (s.relaxed)
        d.warnings.push_back("to reach the face target some collapses turned faces by up to 90 "
                             "degrees (60 otherwise; none against the surface they stand for): "
                             "look at the result where it is coarse");
    if (!s.reached_target)
        d.warnings.push_back(
            "the face target was not reached: no collapse left that keeps the mesh manifold and "
            "unflipped" +
            std::string(d.result.params.max_error > 0.0 ? " and within the error limit" : "") +
            " (" + std::to_string(s.rejected_flip) + " refused as they would flip a face, " +
            std::to_string(s.rejected_topology) + " by the link condition)");
    return d;
}

std::vector<DecimatedLevel> decimate_levels(const JobState& from,
                                            std::span<const std::uint32_t> faces,
                                            mesh::DecimateParams params, const TriMesh* reference,
                                            const mesh::CompareParams& compare,
                                            const Progress* progress)
{
    if (!from.has_mesh())
        throw InvalidInput("decimate_levels: the job has no mesh to make levels of detail of");
    std::vector<DecimatedLevel> levels;
    levels.reserve(faces.size());
    params.ratio = params.max_error = 0.0;
    const JobState* previous = &from;
    for (const std::uint32_t count : faces)
    {
        DecimatedLevel level;
        level.state = *previous;
        params.faces = count;
        params.viewpoint = scan_viewpoint(level.state);
        const auto t0 = std::chrono::steady_clock::now();
        TriMesh m = lend_mesh(level.state);
        DecimateReport d = decimate_against(m, m, params, progress, false);
        return_mesh(level.state, std::move(m), d.result.kept);
        level.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                       .count();
        level.warnings = std::move(d.warnings);
        if (reference)
            level.compare = mesh::compare_surfaces(
                *reference, to_tri_mesh(level.state.cloud, *level.state.faces), compare, progress);
        levels.push_back(std::move(level));
        previous = &levels.back().state;
    }
    return levels;
}

std::optional<Vec3d> scan_viewpoint(const JobState& state)
{
    const ScanCloud& cloud = state.cloud;
    const std::optional<Vec3d> sensor = sensor_position(cloud);
    if (!sensor || state.face_count() == 0)
        return std::nullopt;
    const Vec3d eye = *sensor; // local coordinates, as the positions
    double front = 0.0, all = 0.0;
    for (const Face& f : *state.faces)
    {
        const Vec3d a = cloud.positions[f[0]].cast<double>();
        const Vec3d n = (cloud.positions[f[1]].cast<double>() - a)
                            .cross(cloud.positions[f[2]].cast<double>() - a);
        all += n.norm();
        front += n.dot(eye - a) > 0.0 ? n.norm() : 0.0;
    }
    if (!(front >= kSeenShare * all))
        return std::nullopt;
    return eye + cloud.origin;
}

Step decimate_step()
{
    return {
        .key = "decimate",
        .title = "decimate",
        .summary = "Decimate a mesh by quadric edge collapses, keeping colors and borders",
        .details = "Stops at --faces, at --ratio of the faces or before a collapse costing more "
                   "than --max-error (a distance), whichever comes first. Never flips a face, "
                   "never makes a non-manifold edge or vertex, keeps open borders in place "
                   "(--pair-distance T first zips cracks narrower than T from their tips); "
                   "faces on non-manifold edges are kept as they are. --color quadric (default) "
                   "puts colors in the quadrics so color edges stay sharp; mean gives the "
                   "merged vertex the mean color (the thesis); then a collapse across a color "
                   "boundary (colors more than tau apart, or off a scan's boundary point) "
                   "costs a mean edge length more. The vertices left keep their scan lines, "
                   "sample indices and line breaks. With --quality the JSON has hausdorff, "
                   "mean_distance and color_error "
                   "of the result against the input (as `colorsurf compare` measures them).",
        .needs_lines = false,
        .needs_mesh = true,
        .defaults = [] { return StepParams(DecimateStepParams{{.ratio = kDecimateRatio}}); },
        // No figures of its own in the job: process measures the result against the input scan
        // once (report.json's "quality"), where this would cost about a decimation more.
        .job_defaults =
            [] {
                return StepParams(DecimateStepParams{{.ratio = kJobDecimateRatio}, false});
            },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            const DecimateStepParams& step = params.as<DecimateStepParams>();
            mesh::DecimateParams p = step.decimate;
            p.viewpoint = scan_viewpoint(state);
            TriMesh m = lend_mesh(state);
            const TriMesh input = step.quality ? m : TriMesh{};
            DecimateReport d = decimate_against(m, input, p, ctx.progress, step.quality);
            return_mesh(state, std::move(m), d.result.kept);
            const mesh::DecimateStats& s = d.result.stats;
            StepOutcome out;
            out.params =
                params_to_json(StepParams(DecimateStepParams{d.result.params, step.quality}));
            out.extra = {{"collapses", s.collapses},
                         {"rejected_topology", s.rejected_topology},
                         {"rejected_flip", s.rejected_flip},
                         {"boundary_collapses", s.boundary_collapses},
                         {"locked_vertices", s.locked_vertices},
                         {"kept_faces", s.kept_faces},
                         {"zipped_pairs", s.zipped_pairs},
                         {"max_collapse_error", s.max_error},
                         {"reached_target", s.reached_target},
                         {"relaxed", s.relaxed}};
            if (d.compare)
                out.extra.update(to_json(*d.compare));
            out.warnings = std::move(d.warnings);
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
