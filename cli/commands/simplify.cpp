// SPDX-License-Identifier: MIT
// colorsurf simplify IN OUT: the registered "simplify" step (the five scan-line simplifiers and
// the voxel downsample, keeping color boundaries, SPEC §5).
#include "../common.h"
#include "colorsurf/pipeline/pipeline.h"

namespace colorsurf::cli
{

void add_simplify(CLI::App& app, Context& ctx)
{
    StepCommandHooks hooks;
    hooks.flags = [](CLI::App& cmd)
    { cmd.get_option("--no-color-boundary")->excludes(cmd.get_option("--color-boundary")); };
    add_step_command(app, ctx, *pipeline::find_step("simplify"), std::move(hooks));
}

} // namespace colorsurf::cli
