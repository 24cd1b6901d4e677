// SPDX-License-Identifier: MIT
// colorsurf mesh IN OUT: scan-line triangulation with vertex normals (SPEC §7).
#include "../common.h"
#include "colorsurf/io/file.h"
#include "colorsurf/mesh/checks.h"
#include "colorsurf/mesh/normals.h"
#include "colorsurf/mesh/triangulate.h"
#include "colorsurf/pipeline/pipeline.h"

#include <fmt/format.h>
#include <map>
#include <memory>

namespace colorsurf::cli
{

void add_mesh(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand("mesh", "Triangulate a scan between its scan lines");
    struct Options
    {
        std::string in, out;
        mesh::TriangulateParams p;
        bool closed = false, open = false, no_grid = false, check = false;
        std::string normals = "angle";
        std::vector<double> viewpoint;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("IN", o->in, "Input scan (with scan lines)")->required();
    cmd->add_option("OUT", o->out, "Output mesh (.ply .obj .stl .off .wrl .gltf .glb)")->required();
    cmd->add_option("--max-edge", o->p.max_edge,
                    "No edge longer than this (default: along lines only real line breaks "
                    "stop the mesh; across, 3 x the spacing between lines where the points are)")
        ->check(CLI::NonNegativeNumber);
    auto* closed = cmd->add_flag("--closed", o->closed, "Join the last line to the first");
    cmd->add_flag("--open", o->open, "Never join the last line to the first")->excludes(closed);
    cmd->add_flag("--no-grid", o->no_grid,
                  "Ignore sample indices (PTX/PCD grids): stitch by shortest diagonal");
    cmd->add_option("--normals", o->normals,
                    "Vertex normal weighting: angle, area, unweighted, none")
        ->check(CLI::IsMember({"angle", "area", "unweighted", "none"}))
        ->capture_default_str();
    cmd->add_option("--viewpoint", o->viewpoint, "x,y,z the faces should face")
        ->delimiter(',')
        ->expected(3);
    cmd->add_flag("--check", o->check, "Also report mesh defects (non-manifold, loops, ...)");
    add_common_flags(*cmd, ctx, true);
    cmd->callback(
        [&ctx, o]
        {
            io::format_of(o->out);
            if (!ctx.in_place)
                io::check_not_same_file(o->in, o->out);
            const io::Geometry g = read_input(o->in, ctx);
            require_points(g, o->in);
            if (!g.faces.empty())
                ctx.diagnostics.warn(o->in + ": " + std::to_string(g.faces.size()) +
                                     " faces replaced by the scan-line triangulation");
            mesh::TriangulateParams p = o->p;
            if (o->closed)
                p.closure = mesh::Closure::Closed;
            if (o->open)
                p.closure = mesh::Closure::Open;
            p.organized = !o->no_grid;
            if (o->viewpoint.size() == 3)
                p.viewpoint = Vec3d(o->viewpoint[0], o->viewpoint[1], o->viewpoint[2]);
            auto [r, ms] = pipeline::timed(
                [&]
                {
                    ProgressBar bar(ctx);
                    mesh::TriangulateResult t = mesh::triangulate_scan(g.points, p, bar.get());
                    if (o->normals != "none")
                        mesh::compute_normals(t.mesh,
                                              mesh::normal_weighting_from_string(o->normals));
                    return t;
                });
            if (r.mesh.face_count() == 0)
                ctx.diagnostics.warn(o->in + ": no triangle made: the lines are too far apart "
                                             "for the edge limit, or too short (see --max-edge)");
            ScanCloud points = g.points;
            if (o->normals != "none")
                points.normals = r.mesh.normals;
            write_output(points, r.mesh.faces, o->out, o->in, ctx);

            nlohmann::json j =
                counts(g.points.size(), points.size(), g.faces.size(), r.mesh.face_count(), ms);
            j["params"] = pipeline::to_json(p);
            j["params"]["normals"] = o->normals;
            j["triangulation"] = pipeline::to_json(r.stats);
            std::string text = fmt::format(
                "mesh: {} points in {} lines -> {} triangles ({} strips{}, {} skipped over the "
                "edge limit, {} at line breaks, {} degenerate) ({:.1f} ms) -> {}\n",
                g.points.size(), g.points.line_count(), r.mesh.face_count(), r.stats.strips,
                r.stats.closed ? ", closed" : "", r.stats.long_edge_skipped, r.stats.break_skipped,
                r.stats.degenerate_skipped, ms, o->out);
            if (o->check)
            {
                const mesh::MeshStats st = mesh::mesh_stats(r.mesh);
                j["mesh"] = pipeline::to_json(st);
                text += fmt::format("  {} boundary loops, {} components, {} non-manifold "
                                    "vertices, {} non-manifold edges\n",
                                    st.boundary_loops, st.components, st.non_manifold_vertices,
                                    st.non_manifold_edges);
            }
            finish(ctx, j, text);
        });
}

} // namespace colorsurf::cli
