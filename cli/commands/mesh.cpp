// SPDX-License-Identifier: MIT
// colorsurf mesh IN OUT: the registered "mesh" step (scan-line triangulation with vertex
// normals, SPEC §7) plus --closed/--open and --check.
#include "colorsurf/pipeline/steps/mesh.h"

#include "../common.h"
#include "colorsurf/pipeline/pipeline.h"

#include <fmt/format.h>
#include <memory>

namespace colorsurf::cli
{

void add_mesh(CLI::App& app, Context& ctx)
{
    struct Options
    {
        bool closed = false, open = false, check = false;
    };
    auto o = std::make_shared<Options>();
    StepCommandHooks hooks;
    hooks.flags = [o](CLI::App& cmd)
    {
        auto* closed = cmd.add_flag("--closed", o->closed, "Join the last line to the first");
        cmd.add_flag("--open", o->open, "Never join the last line to the first")->excludes(closed);
        cmd.add_flag("--check", o->check, "Also report mesh defects (non-manifold, loops, ...)");
    };
    hooks.adjust = [o](pipeline::StepParams& params)
    {
        mesh::TriangulateParams& p = params.as<pipeline::MeshStepParams>().triangulation;
        if (o->closed)
            p.closure = mesh::Closure::Closed;
        if (o->open)
            p.closure = mesh::Closure::Open;
    };
    hooks.report = [o](const pipeline::StepReport& r, const pipeline::JobState& state,
                       nlohmann::json& j, std::string& text)
    {
        // The triangulation's counts under their own key too (the CLI contract before steps).
        nlohmann::json stats = r.extra;
        for (const char* key : {"input_lines", "output_lines"})
        {
            stats.erase(key);
            j.erase(key);
        }
        const std::size_t time = text.find(" ("); // "mesh: ... triangles| (N ms) -> OUT"
        text = text.substr(0, time) +
               fmt::format(" ({} strips{}, {} skipped over the edge limit, {} at line breaks, {} "
                           "degenerate)",
                           stats.value("strips", 0), stats.value("closed", false) ? ", closed" : "",
                           stats.value("long_edge_skipped", 0), stats.value("break_skipped", 0),
                           stats.value("degenerate_skipped", 0)) +
               text.substr(time);
        j["triangulation"] = std::move(stats);
        if (o->check && state.faces)
        {
            const mesh::MeshStats st = mesh::mesh_stats(to_tri_mesh(state.cloud, *state.faces));
            j["mesh"] = pipeline::to_json(st);
            text += fmt::format("  {} boundary loops, {} components, {} non-manifold vertices, "
                                "{} non-manifold edges\n",
                                st.boundary_loops, st.components, st.non_manifold_vertices,
                                st.non_manifold_edges);
        }
    };
    add_step_command(app, ctx, *pipeline::find_step("mesh"), std::move(hooks));
}

} // namespace colorsurf::cli
