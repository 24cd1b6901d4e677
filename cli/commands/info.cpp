// SPDX-License-Identifier: MIT
// colorsurf info FILE: what a scan or mesh file holds.
#include "../common.h"
#include "colorsurf/pipeline/pipeline.h"

#include <fmt/format.h>
#include <memory>

namespace colorsurf::cli
{

void add_info(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "info", "Show points, scan lines, line lengths, bbox, colors; mesh stats and defects");
    auto path = std::make_shared<std::string>();
    cmd->add_option("FILE", *path, "Scan or mesh file")->required();
    add_common_flags(*cmd, ctx, false);
    cmd->callback(
        [&ctx, file_ptr = path]
        {
            const std::string& file = *file_ptr;
            auto [geometry, read_ms] = pipeline::timed([&] { return read_input(file, ctx); });
            const auto s = pipeline::summarize(geometry.points);
            nlohmann::json j =
                counts(s.points, s.points, geometry.faces.size(), geometry.faces.size(), read_ms);
            j.update(pipeline::to_json(s));
            j["file"] = file;
            j["format"] = std::string(io::to_string(io::format_of(file)));
            j["faces"] = geometry.faces.size();
            if (const auto& vp = geometry.viewpoint)
            {
                const Eigen::Quaterniond& q = vp->orientation;
                j["viewpoint"] = {{"origin", {vp->origin.x(), vp->origin.y(), vp->origin.z()}},
                                  {"orientation", {q.w(), q.x(), q.y(), q.z()}},
                                  {"applied", vp->applied}};
            }

            std::string text = fmt::format("{}: {}{}, {}\n", file, counted(s.points, "point"),
                                           s.unorganized ? ", unorganized"
                                                         : " in " + counted(s.lines, "scan line"),
                                           counted(geometry.faces.size(), "face"));
            if (s.points > 0)
            {
                if (!s.unorganized) // the "line" of an unorganized cloud is the file's order
                {
                    text += fmt::format("  points per line  min {}  mean {:.1f}  max {}\n",
                                        s.min_line_points, s.mean_line_points, s.max_line_points);
                    text += fmt::format("  line length      min {:.4g}  mean {:.4g}  max {:.4g}\n",
                                        s.min_line_length, s.mean_line_length, s.max_line_length);
                }
                text += fmt::format("  median spacing   {:.4g}\n", s.median_spacing);
                text += fmt::format(
                    "  bbox             [{:.6g}, {:.6g}, {:.6g}] .. [{:.6g}, {:.6g}, {:.6g}]\n",
                    s.bbox.min.x(), s.bbox.min.y(), s.bbox.min.z(), s.bbox.max.x(), s.bbox.max.y(),
                    s.bbox.max.z());
                if (s.colors)
                    text += fmt::format(
                        "  colors           mean ({:.0f}, {:.0f}, {:.0f}), {}{} distinct\n",
                        s.mean_color[0], s.mean_color[1], s.mean_color[2], s.distinct_colors,
                        s.distinct_colors >= 65536 ? "+" : "");
                else
                    text += "  colors           none\n";
                text += fmt::format("  mode             {}{}{}\n", to_string(s.mode),
                                    s.intensity ? ", intensity" : "", s.normals ? ", normals" : "");
                if (!s.origin.isZero())
                    text += fmt::format("  global shift     ({}, {}, {})\n", s.origin.x(),
                                        s.origin.y(), s.origin.z());
            }
            if (const auto& vp = geometry.viewpoint)
            {
                const Eigen::Quaterniond& q = vp->orientation;
                text += fmt::format(
                    "  viewpoint        origin ({}, {}, {}), orientation w x y z ({}, {}, {}, {}), "
                    "{}\n",
                    vp->origin.x(), vp->origin.y(), vp->origin.z(), q.w(), q.x(), q.y(), q.z(),
                    vp->applied ? "applied to the points" : "not applied (--apply-viewpoint)");
            }
            if (!geometry.faces.empty())
            {
                const mesh::MeshStats m =
                    mesh::mesh_stats(to_tri_mesh(geometry.points, geometry.faces));
                j["mesh"] = pipeline::to_json(m);
                text +=
                    fmt::format("  mesh             {} edges, {} boundary edges in {} loops, "
                                "{} components, area {:.6g}\n",
                                m.edges, m.boundary_edges, m.boundary_loops, m.components, m.area);
                text += fmt::format("  edge length      min {:.4g}  mean {:.4g}  max {:.4g}\n",
                                    m.edge_min, m.edge_mean, m.edge_max);
                text += fmt::format("  defects          {} non-manifold edges, {} inconsistent "
                                    "edges, {} non-manifold vertices, {} degenerate faces, {} "
                                    "isolated vertices{}\n",
                                    m.non_manifold_edges, m.inconsistent_edges,
                                    m.non_manifold_vertices, m.degenerate_faces,
                                    m.isolated_vertices, m.is_clean_manifold() ? " (clean)" : "");
            }
            finish(ctx, j, text);
        });
}

} // namespace colorsurf::cli
