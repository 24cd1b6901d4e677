// SPDX-License-Identifier: MIT
// Step "smooth_mesh": Laplace, Taubin or Desbrun smoothing of the job's mesh (SPEC §8). On by
// default with the thesis' Fig 4.8 parameters (Taubin, λ = 0.5, k_PB = 0.1, 10 iterations,
// uniform weights): positions only, colors and faces stay.
#include "colorsurf/mesh/smooth.h"
#include "colorsurf/pipeline/steps/steps.h"

namespace colorsurf::pipeline
{

Step smooth_mesh_step()
{
    return {
        .key = "smooth_mesh",
        .title = "smooth mesh",
        .summary = "Smooth a mesh: laplace, taubin (no shrink) or desbrun (mean-curvature flow)",
        .details = "Positions only: colors, faces and scan lines stay. Border vertices stay "
                   "unless --smooth-boundary (then they slide along the border; its corners "
                   "stay); non-manifold and isolated vertices stay and are counted. Taubin's mu "
                   "comes from lambda and --kpb (1/lambda + 1/mu = kpb) unless --mu is given. "
                   "Desbrun uses cotangent weights and keeps a closed mesh's volume; --implicit "
                   "solves each step (stable for any --step, in squared mean edge lengths).",
        .on_by_default = false, // as smooth: a pipeline choice (docs/FIDELITY.md)
        .needs_lines = false,
        .needs_mesh = true,
        .defaults = [] { return StepParams(mesh::MeshSmoothParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            TriMesh m = lend_mesh(state);
            const mesh::MeshSmoothResult r =
                mesh::smooth_mesh(m, params.as<mesh::MeshSmoothParams>(), ctx.progress);
            return_mesh(state, std::move(m));
            const mesh::MeshSmoothStats& s = r.stats;
            StepOutcome out;
            out.params = params_to_json(StepParams(r.params));
            out.extra = {{"volume_change", s.volume_change},
                         {"rms_displacement", s.rms_displacement},
                         {"moved_vertices", s.moved},
                         {"fixed_boundary_vertices", s.fixed_boundary},
                         {"fixed_non_manifold_vertices", s.fixed_non_manifold},
                         {"isolated_vertices", s.isolated},
                         {"degenerate_faces", s.degenerate_faces},
                         {"clamped_cotangents", s.clamped_cotangents}};
            if (r.params.implicit)
                out.extra["solver_iterations"] = s.solver_iterations;
            if (s.fixed_non_manifold > 0)
                out.warnings.push_back(std::to_string(s.fixed_non_manifold) +
                                       " non-manifold vertices left in place");
            if (s.clamped_cotangents > 0)
                out.warnings.push_back(std::to_string(s.clamped_cotangents) +
                                       " cotangents of near-degenerate corners clamped");
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
