// SPDX-License-Identifier: MIT
// Step "flip_normals": turns a mesh inside out (each face's winding reversed, vertex normals
// negated). Off in the job by default; a step that is one file and one registration.
#include "colorsurf/pipeline/steps/steps.h"

#include <utility>

namespace colorsurf::pipeline
{

namespace
{

struct FlipNormalsParams
{
    bool normals = true; ///< negate the vertex normals too
};

template <class V>
void visit_params(FlipNormalsParams& p, V&& v)
{
    v(p.normals, {.key = "normals",
                  .help = "Negate the vertex normals too",
                  .flag = "--keep-normals",
                  .flag_help = "Keep the vertex normals as they are (flip the faces only)"});
}

} // namespace

Step flip_normals_step()
{
    return {
        .key = "flip_normals",
        .title = "flip normals",
        .summary = "Turn a mesh inside out: reverse every face's winding and negate the normals",
        .details = "For a mesh whose faces face away from the viewer (drawn dark or culled).",
        .on_by_default = false,
        .needs_lines = false,
        .needs_mesh = true,
        .defaults = [] { return StepParams(FlipNormalsParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext&)
        {
            for (Face& f : *state.faces)
                std::swap(f[1], f[2]);
            if (params.as<FlipNormalsParams>().normals)
                for (Vec3f& n : state.cloud.normals)
                    n = -n;
            StepOutcome out;
            out.params = params_to_json(params);
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
