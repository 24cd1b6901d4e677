// SPDX-License-Identifier: MIT
// Step "mesh": scan-line triangulation with vertex normals (SPEC §7).
#include "colorsurf/pipeline/steps/mesh.h"

#include "colorsurf/mesh/checks.h"
#include "colorsurf/pipeline/report.h"
#include "colorsurf/pipeline/steps/steps.h"
#include "colorsurf/scan/color_boundary.h"

#include <algorithm>
#include <cmath>

namespace colorsurf::pipeline
{

Step mesh_step()
{
    return {
        .key = "mesh",
        .title = "mesh",
        .summary = "Triangulate a scan between its scan lines",
        .details = "Neighbouring lines are stitched by the shortest diagonal (or cell by cell "
                   "of the scanner's grid when the points have sample indices); a triangle never "
                   "spans a line break, and across lines it may reach 3 x the spacing between "
                   "lines where its points are.",
        .makes_mesh = true,
        .defaults = [] { return StepParams(MeshStepParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            const auto& p = params.as<MeshStepParams>();
            mesh::TriangulateResult t =
                mesh::triangulate_scan(state.cloud, p.triangulation, ctx.progress);
            if (p.normals != VertexNormals::None)
            {
                constexpr mesh::NormalWeighting weighting[] = {mesh::NormalWeighting::Angle,
                                                               mesh::NormalWeighting::Area,
                                                               mesh::NormalWeighting::Unweighted};
                mesh::compute_normals(t.mesh, weighting[static_cast<int>(p.normals)]);
                state.cloud.normals = std::move(t.mesh.normals);
            }
            // The scan's color-boundary points (SPEC §5, the thesis' rule along the lines)
            // stay marked on the points, for decimation.
            const Mask boundary = scan::color_boundaries(state.cloud);
            state.cloud.flags.clear();
            if (std::find(boundary.begin(), boundary.end(), 1) != boundary.end())
            {
                state.cloud.flags.assign(state.cloud.size(), 0);
                for (std::size_t i = 0; i < boundary.size(); ++i)
                    if (boundary[i])
                        state.cloud.flags[i] |= vertex_flag::color_boundary;
            }
            StepOutcome out;
            out.params = params_to_json(params);
            out.extra = to_json(t.stats);
            // Points that are no scan grid (a PTX "scan" of points spread over kilometres)
            // stitch into a crumpled sheet: say so rather than hand it on.
            const mesh::FoldStats folds = mesh::count_folds(t.mesh);
            out.extra["interior_edges"] = folds.interior_edges;
            out.extra["folded_edges"] = folds.folded_edges;
            if (folds.share() > kFoldWarningShare)
                out.warnings.push_back("the points do not look like a scan grid: " +
                                       readable_number(std::round(100.0 * folds.share())) +
                                       " % of the mesh's edges fold (their faces more than " +
                                       readable_number(mesh::kFoldAngleDeg) +
                                       " degrees apart); is this file a scan?");
            if (t.mesh.face_count() == 0)
                out.warnings.push_back(
                    "the mesh step made no triangle: the lines are too far apart for the edge "
                    "limit, or too short; check " +
                    param_names(ctx, "mesh", params, {"max_edge"}));
            state.faces = std::move(t.mesh.faces);
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
