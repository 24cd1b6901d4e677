// SPDX-License-Identifier: MIT
// colorsurf compare A B: how far B is from A in shape (symmetric Hausdorff and mean distance)
// and in color (at the closest point of B to each sample of A), mesh/metrics.h.
#include "../common.h"
#include "colorsurf/pipeline/pipeline.h"
#include "colorsurf/pipeline/step.h"

#include <deque>
#include <fmt/format.h>
#include <memory>

namespace colorsurf::cli
{

void add_compare(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "compare", "Distances (Hausdorff, mean) and color error of B against the reference A");
    struct Options
    {
        std::string a, b;
        mesh::CompareParams params;
        std::vector<ParamField> fields;
        std::deque<std::string> choices;
    };
    auto o = std::make_shared<Options>();
    o->fields = param_fields(o->params);
    cmd->add_option("A", o->a, "The reference: a mesh, or a scan (compared at its points)")
        ->required();
    cmd->add_option("B", o->b, "The mesh or scan to compare with it")->required();
    add_param_flags(*cmd, o->fields, o->choices);
    cmd->footer("Each mesh is sampled at the vertices its faces use and at --samples random "
                "points spread by area; each sample's distance is to the closest point of the "
                "other surface (exact, on its triangles; below the float resolution of the "
                "coordinates, 0). Vertices no face uses are no part of a surface: counted "
                "(unused_vertices), not compared. A file without faces is its points. "
                "color_error: for each sample of A, |its color - B's color interpolated at the "
                "closest point|, RGB on 0..255 and CIE76 delta E.");
    add_common_flags(*cmd, ctx, false);
    cmd->callback(
        [&ctx, o]
        {
            const io::Geometry a = read_input(o->a, ctx), b = read_input(o->b, ctx);
            require_points(a, o->a);
            require_points(b, o->b);
            const TriMesh ma = to_tri_mesh(a.points, a.faces), mb = to_tri_mesh(b.points, b.faces);
            const ProgressBar bar(ctx);
            auto [r, ms] = [&]
            {
                try
                {
                    return pipeline::timed(
                        [&] { return mesh::compare_surfaces(ma, mb, o->params, bar.get()); });
                }
                catch (const TooLarge& e)
                {
                    for (const ParamField& f : o->fields)
                        if (f.info.key == e.key())
                            throw usage_error(e.named(flag_of(f.info)));
                    throw;
                }
            }();
            for (const auto& [file, side] : {std::pair{&o->a, &r.a_to_b}, {&o->b, &r.b_to_a}})
                if (side->unused_vertices > 0)
                    ctx.diagnostics.warn(*file + ": " + std::to_string(side->unused_vertices) +
                                         (side->unused_vertices == 1 ? " vertex" : " vertices") +
                                         " used by no face, not compared (no part of the "
                                         "surface)");
            nlohmann::json j =
                counts(ma.vertex_count(), mb.vertex_count(), ma.face_count(), mb.face_count(), ms);
            j.update(pipeline::to_json(r));
            j["params"] = pipeline::params_to_json(pipeline::StepParams(o->params));
            std::string text = fmt::format("{} vs {}: Hausdorff {:.6g}, mean distance {:.6g}", o->b,
                                           o->a, r.hausdorff, r.mean_distance);
            if (r.color_error)
                text +=
                    fmt::format(", color error mean {:.3g} p95 {:.3g} (delta E {:.3g} / {:.3g})",
                                r.color_error->mean, r.color_error->p95,
                                r.color_error_delta_e->mean, r.color_error_delta_e->p95);
            else
                text += ", no color error (one of them has no colors)";
            text += fmt::format(" ({:.0f} ms)\n", ms);
            finish(ctx, j, text);
        });
}

} // namespace colorsurf::cli
