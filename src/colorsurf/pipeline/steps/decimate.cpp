// SPDX-License-Identifier: MIT
// Step "decimate": QEM edge collapses of the job's mesh with colors in the quadrics (SPEC §10),
// and how far the result moved from its input (Hausdorff, mean distance, color error). Off by
// default.
#include "colorsurf/mesh/decimate.h"

#include "colorsurf/mesh/metrics.h"
#include "colorsurf/pipeline/pipeline.h"
#include "colorsurf/pipeline/steps/steps.h"

namespace colorsurf::pipeline
{

Step decimate_step()
{
    return {
        .key = "decimate",
        .title = "decimate",
        .summary = "Decimate a mesh by quadric edge collapses, keeping colors and borders",
        .details = "Stops at --faces, at --ratio of the faces or before a collapse costing more "
                   "than --max-error (a distance), whichever comes first. Never flips a face, "
                   "never makes a non-manifold edge or vertex, keeps open borders in place; "
                   "faces on non-manifold edges are kept as they are. --color quadric (default) "
                   "puts colors in the quadrics so color edges stay sharp; mean gives the "
                   "merged vertex the mean color (the thesis); then a collapse across a color "
                   "boundary (colors more than tau apart, or off a scan's boundary point) "
                   "costs a mean edge length more. Vertices left are on no scan "
                   "line. The JSON has hausdorff, mean_distance and color_error of the result "
                   "against the input.",
        .on_by_default = false,
        .needs_lines = false,
        .needs_mesh = true,
        .defaults = [] { return StepParams(mesh::DecimateParams{.ratio = 0.5}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            TriMesh& m = *state.mesh;
            const TriMesh input = m;
            const mesh::DecimateResult r =
                mesh::decimate(m, params.as<mesh::DecimateParams>(), ctx.progress);
            cloud_from_mesh(state);
            const mesh::DecimateStats& s = r.stats;
            StepOutcome out;
            out.params = params_to_json(StepParams(r.params));
            out.extra = {{"collapses", s.collapses},
                         {"rejected_topology", s.rejected_topology},
                         {"rejected_flip", s.rejected_flip},
                         {"boundary_collapses", s.boundary_collapses},
                         {"locked_vertices", s.locked_vertices},
                         {"kept_faces", s.kept_faces},
                         {"max_collapse_error", s.max_error},
                         {"reached_target", s.reached_target}};
            if (m.vertex_count() > 0 && input.vertex_count() > 0)
                out.extra.update(to_json(mesh::compare_surfaces(input, m, {}, ctx.progress)));
            if (const auto& asked = params.as<mesh::DecimateParams>();
                asked.color == mesh::DecimateColor::Quadric && asked.tau != 0.0)
                out.warnings.push_back("the color-boundary threshold applies with the mean color "
                                       "only: the color quadrics keep color edges themselves");
            if (s.kept_faces > 0)
                out.warnings.push_back(std::to_string(s.kept_faces) +
                                       " faces on non-manifold edges kept as they are");
            if (!s.reached_target)
                out.warnings.push_back("the face target was not reached: no collapse left "
                                       "that keeps the mesh manifold, unflipped and within "
                                       "--max-error");
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
