// SPDX-License-Identifier: MIT
// colorsurf delete IN OUT: redundant-data deletion through the camera, by line, by partition
// (SPEC §2).
#include "colorsurf/pipeline/delete.h"

#include "../common.h"
#include "colorsurf/core/error.h"
#include "colorsurf/io/camera_json.h"
#include "colorsurf/pipeline/pipeline.h"

#include <fmt/format.h>
#include <memory>
#include <sstream>

namespace colorsurf::cli
{

namespace
{

// "x,y x,y ..." (window pixels, origin top-left).
std::vector<Vec2d> parse_polygon(const std::string& text)
{
    std::vector<Vec2d> out;
    std::istringstream in(text);
    std::string vertex;
    while (in >> vertex)
    {
        double x = 0, y = 0;
        char comma = 0;
        std::istringstream v(vertex);
        if (!(v >> x >> comma >> y) || comma != ',' || !v.eof())
            throw InvalidInput("--polygon: expected 'x,y x,y ...' in pixels, got '" + vertex + "'");
        out.emplace_back(x, y);
    }
    if (out.size() < 3)
        throw InvalidInput("--polygon: needs at least 3 vertices, got " +
                           std::to_string(out.size()));
    return out;
}

} // namespace

void add_delete(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "delete", "Delete points in a screen polygon, whole lines, or a spatial partition");
    struct Options
    {
        std::string in, out, polygon, camera, removed;
        bool visible_only = false, keep_inside = false, components = false;
        std::vector<std::uint32_t> lines;
        std::uint32_t min_line_points = 0;
        double min_line_length = 0;
        std::vector<double> box, halfspace;
        pipeline::ComponentSelection component;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("IN", o->in, "Input scan")->required();
    cmd->add_option("OUT", o->out, "Output scan")->required();
    auto* poly = cmd->add_option("--polygon", o->polygon,
                                 "Screen polygon \"x,y x,y ...\" in pixels (origin top-left)");
    cmd->add_option("--camera", o->camera, "Camera JSON (view, projection, viewport)")->needs(poly);
    poly->needs("--camera");
    cmd->add_flag("--visible-only", o->visible_only, "Only points not occluded in the view")
        ->needs(poly);
    auto* lines =
        cmd->add_option("--lines", o->lines, "Scan-line indices, e.g. 0,5,7")->delimiter(',');
    auto* minp = cmd->add_option("--min-line-points", o->min_line_points,
                                 "Delete lines with fewer points (broken lines)");
    auto* minl =
        cmd->add_option("--min-line-length", o->min_line_length, "Delete lines shorter than this")
            ->check(limits_check(param_info<scan::BrokenLineParams>("min_length")));
    auto* box = cmd->add_option("--box", o->box, "World box x0,y0,z0,x1,y1,z1")
                    ->delimiter(',')
                    ->expected(6);
    auto* half = cmd->add_option("--halfspace", o->halfspace,
                                 "Plane point and normal px,py,pz,nx,ny,nz: the positive side")
                     ->delimiter(',')
                     ->expected(6);
    auto* comp = cmd->add_flag("--components", o->components,
                               "Everything outside the largest connected component(s)");
    cmd->add_option("--radius", o->component.radius,
                    "Component linking radius (default 3 x the spacing of the sparsest points)")
        ->check(limits_check(param_info<scan::ComponentParams>("radius")))
        ->needs(comp);
    cmd->add_option("--keep-largest", o->component.keep_largest, "Components kept")
        ->check(limits_check(param_info<scan::ComponentParams>("keep_largest")))
        ->needs(comp);
    cmd->add_flag("--keep-inside", o->keep_inside, "Keep the selection, delete the rest");
    cmd->add_option("--removed", o->removed,
                    "Also write the points deleted, with every channel and their scan lines, to "
                    "this scan file (written with OUT, or neither)");
    for (auto* a : {poly, lines, minp, box, half, comp})
        for (auto* b : {poly, lines, minp, box, half, comp})
            if (a != b)
                a->excludes(b);
    for (auto* b : {poly, lines, box, half, comp})
        minl->excludes(b);
    add_common_flags(*cmd, ctx, true);
    cmd->callback(
        [&ctx, o, poly, lines, minp, minl, box, half, comp]
        {
            const bool broken = minp->count() || minl->count();
            if (!poly->count() && !lines->count() && !broken && !box->count() && !half->count() &&
                !comp->count())
                throw CLI::RequiredError("one of --polygon, --lines, --min-line-points, "
                                         "--min-line-length, --box, --halfspace, --components");
            pipeline::DeleteParams params{.keep_inside = o->keep_inside};
            if (poly->count())
                params.select = pipeline::PolygonSelection{
                    io::read_camera(o->camera), parse_polygon(o->polygon), o->visible_only};
            else if (lines->count())
                params.select = pipeline::LineSelection{o->lines};
            else if (broken)
                params.select =
                    pipeline::BrokenLineSelection{o->min_line_points, o->min_line_length};
            else if (box->count())
            {
                BBox b;
                b.add(Vec3d(o->box[0], o->box[1], o->box[2]));
                b.add(Vec3d(o->box[3], o->box[4], o->box[5]));
                params.select = pipeline::BoxSelection{b};
            }
            else if (half->count())
            {
                if (o->halfspace[3] == 0 && o->halfspace[4] == 0 && o->halfspace[5] == 0)
                    throw CLI::ValidationError("--halfspace",
                                               "the plane's normal nx,ny,nz must not be 0,0,0");
                params.select = pipeline::HalfspaceSelection{
                    Vec3d(o->halfspace[0], o->halfspace[1], o->halfspace[2]),
                    Vec3d(o->halfspace[3], o->halfspace[4], o->halfspace[5])};
            }
            else
                params.select = o->component;
            run_scan_step(
                ctx, "delete", o->in, o->out,
                [&](const ScanCloud& cloud)
                {
                    for (const std::uint32_t line : o->lines)
                        if (line >= cloud.line_count())
                            throw InvalidParameter(
                                "--lines: line " + std::to_string(line) + " is out of range: " +
                                o->in + " has " + counted(cloud.line_count(), "scan line") +
                                (cloud.line_count() > 0
                                     ? " (0.." + std::to_string(cloud.line_count() - 1) + ")"
                                     : ""));
                    const ProgressBar bar(ctx);
                    pipeline::JobState state{cloud, {}};
                    auto [outcome, ms] = pipeline::timed(
                        [&] { return pipeline::delete_points(state, params, bar.get()); });
                    for (const std::string& w : outcome.warnings)
                        ctx.diagnostics.warn(o->in + ": " + w);
                    return StepOutput{std::move(state.cloud), outcome.params, outcome.extra, ms,
                                      std::move(outcome.kept)};
                },
                o->removed);
        });
}

} // namespace colorsurf::cli
