// SPDX-License-Identifier: MIT
// Step "fill_holes": closes the holes of the job's mesh up to a size (issue 31), or every loop
// with --watertight; the new vertices blend their rim's colors. Off by default in the job.
#include "colorsurf/mesh/fill_holes.h"

#include "colorsurf/pipeline/steps/steps.h"

#include <algorithm>
#include <string>
#include <vector>

namespace colorsurf::pipeline
{

namespace
{

// The loops left open listed in the report, the largest first.
constexpr std::size_t kListedLoops = 20;

} // namespace

Step fill_holes_step()
{
    return {
        .key = "fill_holes",
        .title = "fill holes",
        .summary = "Close a mesh's holes up to a size, refined, faired and colored from their rim",
        .details =
            "Fills every boundary loop of at most --max-edges edges (default 100) or whose fill "
            "has at most --max-area (squared scan units); each piece's outer border (its longest "
            "loop, spanning at least half of it: an open scan's edge) stays open unless "
            "--fill-border. --watertight closes every loop, the border too, and reports what it "
            "could not close (a rim through a non-manifold edge). Each hole is triangulated by "
            "Liepa's program (least worst dihedral angle, then least area), refined to the edge "
            "length around it and faired (bi-Laplacian, the rim and the ring around it fixed); "
            "a new vertex takes the harmonic blend of the rim's colors (and every other channel) "
            "and lies on no scan line. No face is flipped, no edge made non-manifold.",
        .on_by_default = false,
        .needs_lines = false,
        .needs_mesh = true,
        .defaults = [] { return StepParams(mesh::FillHolesParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            TriMesh m = lend_mesh(state);
            const std::size_t old_vertices = m.vertex_count();
            const mesh::FillHolesResult r =
                mesh::fill_holes(m, params.as<mesh::FillHolesParams>(), ctx.progress);
            // The old vertices come first, in order; the new ones are on no scan line.
            std::vector<std::uint32_t> birth;
            if (m.vertex_count() > old_vertices)
            {
                birth.assign(m.vertex_count(), kNewVertex);
                for (std::size_t v = 0; v < old_vertices; ++v)
                    birth[v] = static_cast<std::uint32_t>(v);
            }
            return_mesh(state, std::move(m), birth);

            const mesh::FillHolesStats& s = r.stats;
            StepOutcome out;
            out.params = params_to_json(StepParams(r.params));
            std::vector<const mesh::HoleReport*> left;
            for (const mesh::HoleReport& h : r.holes)
                if (h.status != mesh::HoleStatus::Filled)
                    left.push_back(&h);
            std::stable_sort(left.begin(), left.end(),
                             [](const mesh::HoleReport* a, const mesh::HoleReport* b)
                             { return a->edges > b->edges; });
            nlohmann::json listed = nlohmann::json::array();
            for (std::size_t i = 0; i < left.size() && i < kListedLoops; ++i)
                listed.push_back({{"edges", left[i]->edges},
                                  {"perimeter", left[i]->perimeter},
                                  {"why", std::string(to_word(left[i]->status))}});
            std::size_t largest_filled = 0;
            for (const mesh::HoleReport& h : r.holes)
                if (h.status == mesh::HoleStatus::Filled)
                    largest_filled = std::max<std::size_t>(largest_filled, h.edges);
            out.extra = {{"holes", s.holes},
                         {"filled", s.filled},
                         {"left", s.left()},
                         {"too_large", s.too_large},
                         {"border", s.border},
                         {"non_manifold", s.non_manifold},
                         {"failed", s.failed},
                         {"new_vertices", s.new_vertices},
                         {"new_faces", s.new_faces},
                         {"largest_filled_edges", largest_filled},
                         {"unfaired", s.fair_fallbacks},
                         {"left_loops", listed}};
            const std::size_t unclosable = s.non_manifold + s.failed;
            if (unclosable > 0)
                out.warnings.push_back(
                    std::to_string(unclosable) + " loop" + (unclosable == 1 ? "" : "s") +
                    " could not be closed: " + std::to_string(s.non_manifold) +
                    " run through a non-manifold or inconsistently wound edge, " +
                    std::to_string(s.failed) +
                    " have no triangulation without an edge the mesh already has" +
                    (r.params.watertight ? ": the mesh is not watertight" : ""));
            if (s.fair_fallbacks > 0)
                out.warnings.push_back(std::to_string(s.fair_fallbacks) +
                                       " fills could not be faired and stay flat");
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
