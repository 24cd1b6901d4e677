// SPDX-License-Identifier: MIT
// Step "reconstruct": a surface through an unorganized cloud, where no scan line tells the
// neighbours (issue 31): CGAL's advancing front over the points themselves, so the mesh's
// vertices are the job's points with every channel.
#include "colorsurf/mesh/reconstruct.h"

#include "colorsurf/core/line_breaks.h"
#include "colorsurf/pipeline/report.h"
#include "colorsurf/pipeline/steps/mesh.h"
#include "colorsurf/pipeline/steps/steps.h"

namespace colorsurf::pipeline
{

namespace
{

struct ReconstructStepParams
{
    mesh::ReconstructParams reconstruction;
    VertexNormals normals = VertexNormals::Angle;
};

template <class V>
void visit_params(ReconstructStepParams& p, V&& v)
{
    visit_params(p.reconstruction, v);
    v(p.normals, {.key = "normals", .help = "Vertex normal weighting"});
}

} // namespace

Step reconstruct_step()
{
    return {
        .key = "reconstruct",
        .title = "reconstruct",
        .summary = "Mesh an unorganized cloud: a surface through its points (no scan lines needed)",
        .details = "CGAL's advancing-front surface reconstruction over a 3D Delaunay "
                   "triangulation of the points: the surface grows from its most plausible "
                   "triangle, a candidate taken when it continues the surface smoothly "
                   "(--beta-deg) or is no larger than its neighbour (--radius-ratio), none longer "
                   "round than --max-perimeter. The vertices are the points themselves, with "
                   "their colors and every channel; points it does not reach stay in no face.",
        .on_by_default = false,
        .needs_lines = false,
        .makes_mesh = true,
        .defaults = [] { return StepParams(ReconstructStepParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            const auto& p = params.as<ReconstructStepParams>();
            std::optional<Vec3f> sensor;
            if (const std::optional<Vec3d> s = sensor_position(state.cloud))
                sensor = s->cast<float>();
            mesh::ReconstructResult r = mesh::reconstruct_surface(
                state.cloud.positions, p.reconstruction, ctx.progress, sensor);
            TriMesh normals_of;
            normals_of.positions = state.cloud.positions;
            normals_of.faces = r.faces;
            if (p.normals != VertexNormals::None)
            {
                constexpr mesh::NormalWeighting weighting[] = {mesh::NormalWeighting::Angle,
                                                               mesh::NormalWeighting::Area,
                                                               mesh::NormalWeighting::Unweighted};
                mesh::compute_normals(normals_of, weighting[static_cast<int>(p.normals)]);
                state.cloud.normals = std::move(normals_of.normals);
            }
            state.cloud.flags.clear(); // no scan line to find color boundaries along
            StepOutcome out;
            ReconstructStepParams used = p;
            used.reconstruction.max_perimeter = r.max_perimeter;
            out.params = params_to_json(StepParams(used));
            out.extra = {{"used_points", r.used_points},
                         {"components", r.components},
                         {"flipped_components", r.flipped}};
            if (r.flat)
                out.warnings.push_back("the points span no volume (all on one plane or fewer "
                                       "than 4): no surface was made");
            else if (double(state.cloud.size() - r.used_points) >
                     kRemovalWarningShare * double(state.cloud.size()))
                out.warnings.push_back(
                    std::to_string(state.cloud.size() - r.used_points) + " of " +
                    std::to_string(state.cloud.size()) +
                    " points are in no triangle: sparse or noisy parts; check " +
                    param_names(ctx, "reconstruct", params, {"max_perimeter", "radius_ratio"}));
            state.faces = std::move(r.faces);
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
