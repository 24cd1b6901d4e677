// SPDX-License-Identifier: MIT
// Step "subdivide": curved (Volino/Phong), Loop or midpoint subdivision of the job's mesh
// (SPEC §9). Off by default: it multiplies the faces.
#include "colorsurf/mesh/subdivide.h"

#include "colorsurf/pipeline/steps/steps.h"

namespace colorsurf::pipeline
{

Step subdivide_step()
{
    return {
        .key = "subdivide",
        .title = "subdivide",
        .summary = "Subdivide a mesh: curved (on the surface the normals describe), loop or "
                   "midpoint",
        .details = "Every edge longer than --min-edge is split (0: every edge, x4 faces a step); "
                   "faces split 1->2, 1->3 or 1->4, so no T-junction is made. A new vertex "
                   "takes the mean color of its edge's ends (loop: Loop's weights) and lies on "
                   "no scan line; normals are recomputed.",
        .on_by_default = false,
        .needs_lines = false,
        .needs_mesh = true,
        .defaults = [] { return StepParams(mesh::SubdivideParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            TriMesh m = lend_mesh(state);
            const std::size_t old_vertices = m.vertex_count();
            const mesh::SubdivideResult r =
                mesh::subdivide(m, params.as<mesh::SubdivideParams>(), ctx.progress);
            // The old vertices come first; the new ones are on no scan line.
            std::vector<std::uint32_t> birth(m.vertex_count(), kNewVertex);
            for (std::size_t v = 0; v < old_vertices && v < birth.size(); ++v)
                birth[v] = static_cast<std::uint32_t>(v);
            return_mesh(state, std::move(m), birth);
            const mesh::SubdivideStats& s = r.stats;
            StepOutcome out;
            out.params = params_to_json(StepParams(r.params));
            out.extra = {
                {"split_edges", s.split_edges},   {"faces_1to2", s.faces_1to2},
                {"faces_1to3", s.faces_1to3},     {"faces_1to4", s.faces_1to4},
                {"border_edges", s.border_edges}, {"non_manifold_edges", s.non_manifold_edges}};
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
