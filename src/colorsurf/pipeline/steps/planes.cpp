// SPDX-License-Identifier: MIT
// Step "planes": RANSAC shapes (scan/shapes.h) found and removed, a floor or a table top (or
// kept alone), from a pipeline file as from the command line.
#include "colorsurf/pipeline/delete.h"
#include "colorsurf/pipeline/steps/steps.h"
#include "colorsurf/scan/shapes.h"

#include <string>

namespace colorsurf::pipeline
{

namespace
{

struct PlanesParams
{
    scan::ShapeParams shapes;
    bool keep_shapes = false;
};

template <class V>
void visit_params(PlanesParams& p, V&& v)
{
    visit_params(p.shapes, v);
    v(p.keep_shapes,
      {.key = "keep_shapes", .help = "Keep only the shapes' points and delete the rest"});
}

nlohmann::json shape_json(const scan::Shape& s)
{
    nlohmann::json j = {{"shape", to_word(s.kind)},
                        {"inliers", s.inliers},
                        {"rms", s.rms},
                        {"hypotheses", s.hypotheses}};
    if (s.kind == scan::ShapeKind::Plane)
    {
        j["normal"] = {s.normal.x(), s.normal.y(), s.normal.z()};
        j["d"] = s.d;
    }
    else
    {
        j["center"] = {s.center.x(), s.center.y(), s.center.z()};
        j["radius"] = s.radius;
    }
    return j;
}

} // namespace

Step planes_step()
{
    return {
        .key = "planes",
        .title = "planes",
        .summary = "Find planes (a floor, a table top) or spheres by RANSAC and delete them (or "
                   "keep only them)",
        .details = "Finds up to --count shapes one after the other, each the largest of the points "
                   "left, with at least --min-points inliers and --min-share of the points. An "
                   "inlier lies within --threshold of the shape; by default the threshold follows "
                   "the data: seen from a sensor, 2 typical depth steps along the point's ray or 1 "
                   "sample spacing at its range, else 3 median spacings. --axis (with "
                   "--axis-angle) takes only planes facing that way: the floor and the table with "
                   "the up direction. With normals, an inlier's normal is within --max-angle of "
                   "the shape's. Same --seed, same shapes. Scan lines, colors and every channel "
                   "are kept for what stays; a run deleted inside a line becomes a line break.",
        .on_by_default = false,
        .needs_lines = false,
        .deletes = true,
        .defaults = [] { return StepParams(PlanesParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            PlanesParams p = params.as<PlanesParams>();
            const scan::ShapeResult r = scan::find_shapes(state.cloud, p.shapes, ctx.progress);
            StepOutcome out;
            out.kept = p.keep_shapes ? inside(r.selected) : outside(r.selected);
            delete_selected(state, r.selected, p.keep_shapes);
            p.shapes = r.params; // a threshold derived once filled in
            out.params = params_to_json(StepParams(p));
            nlohmann::json shapes = nlohmann::json::array();
            for (const scan::Shape& s : r.shapes)
                shapes.push_back(shape_json(s));
            out.extra = {{"shapes", shapes},
                         {"found", r.shapes.size()},
                         {"on_shapes", r.selected.count()},
                         {"median_threshold", r.median_threshold},
                         {"threshold_by_range", r.by_range}};
            if (r.shapes.size() < p.shapes.count)
                out.warnings.push_back(
                    "found " + std::to_string(r.shapes.size()) + " of the " +
                    counted(p.shapes.count, to_word(p.shapes.shape)) + " asked for (each needs " +
                    param_names(ctx, "planes", params, {"min_points", "min_share"}) + ")" +
                    (r.shapes.empty()
                         ? (p.keep_shapes ? ": every point deleted" : ": nothing deleted")
                         : ""));
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
