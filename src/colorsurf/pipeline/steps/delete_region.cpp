// SPDX-License-Identifier: MIT
// Step "delete_region": the points in a world box or on one side of a plane (SPEC §2, the
// partition of redundant-data deletion), from a pipeline file as from the command line.
#include "colorsurf/pipeline/delete.h"
#include "colorsurf/pipeline/steps/steps.h"

namespace colorsurf::pipeline
{

namespace
{

struct DeleteRegionParams
{
    std::optional<BBox> box;
    std::optional<Vec3d> plane_point;
    std::optional<Vec3d> plane_normal;
    bool keep_inside = false;
};

template <class V>
void visit_params(DeleteRegionParams& p, V&& v)
{
    v(p.box, {.key = "box",
              .help = "Delete the points in this world box: x0,y0,z0,x1,y1,z1",
              .unit = Unit::Length});
    v(p.plane_point, {.key = "plane_point",
                      .help = "With plane_normal: delete the points on the normal's side of the "
                              "plane through this point",
                      .unit = Unit::Length});
    v(p.plane_normal, {.key = "plane_normal", .help = "The plane's normal nx,ny,nz (not 0,0,0)"});
    v(p.keep_inside, {.key = "keep_inside",
                      .help = "Keep the region (the box, the normal's side) and delete the rest"});
}

} // namespace

Step delete_region_step()
{
    return {
        .key = "delete_region",
        .title = "delete region",
        .summary = "Delete the points in a box or on one side of a plane (or keep only them)",
        .details = "Give --box, or --plane-point with --plane-normal (the side the normal points "
                   "to). With neither, nothing is deleted. --keep-inside keeps the region "
                   "instead. Scan lines, colors and every channel are kept for what stays; a "
                   "run deleted inside a line becomes a line break.",
        .on_by_default = false,
        .needs_lines = false,
        .deletes = true,
        .defaults = [] { return StepParams(DeleteRegionParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            const auto& p = params.as<DeleteRegionParams>();
            auto name = [&](std::string_view key)
            { return param_names(ctx, "delete_region", params, {key}); };
            if (p.plane_point.has_value() != p.plane_normal.has_value())
                throw InvalidParameter(name(p.plane_point ? "plane_normal" : "plane_point") +
                                       " is needed with " +
                                       name(p.plane_point ? "plane_point" : "plane_normal"));
            if (p.box && p.plane_point)
                throw InvalidParameter("give " + name("box") + " or " + name("plane_point") +
                                       " and " + name("plane_normal") + ", not both");
            if (p.plane_normal && p.plane_normal->norm() == 0.0)
                throw InvalidParameter(name("plane_normal") + " must not be 0,0,0");
            StepOutcome out;
            if (!p.box && !p.plane_point)
            {
                out.kept = Keep(state.cloud.size(), 1);
                out.warnings.push_back("no region given (" + name("box") + ", or " +
                                       name("plane_point") + " and " + name("plane_normal") +
                                       "): nothing deleted");
            }
            else
            {
                DeleteParams d{.keep_inside = p.keep_inside};
                if (p.box)
                    d.select = BoxSelection{*p.box};
                else
                    d.select = HalfspaceSelection{*p.plane_point, *p.plane_normal};
                // A deliberate deletion: no warning for how much it removes.
                out = delete_points(state, d, ctx.progress);
                out.name.clear(); // the step's title
            }
            out.params = params_to_json(params);
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
