// SPDX-License-Identifier: MIT
// colorsurf simplify IN OUT: the registered "simplify" step (the five scan-line simplifiers and
// the voxel downsample, keeping color boundaries, SPEC §5). A method's own flag selects it
// (--tolerance: chord), and --color-boundary does not go with --no-color-boundary
// (ParamInfo::applies, the same rules as in a pipeline file).
#include "../common.h"
#include "colorsurf/pipeline/pipeline.h"

namespace colorsurf::cli
{

void add_simplify(CLI::App& app, Context& ctx)
{
    add_step_command(app, ctx, *pipeline::find_step("simplify"));
}

} // namespace colorsurf::cli
