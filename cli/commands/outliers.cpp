// SPDX-License-Identifier: MIT
// colorsurf outliers IN OUT: the registered "outliers" step; the method follows from the flags
// given (--radius or --min-neighbors: radius) unless --method says it (ParamInfo::applies, the
// same rule as in a pipeline file).
#include "colorsurf/pipeline/steps/outliers.h"

#include "../common.h"

namespace colorsurf::cli
{

void add_outliers(CLI::App& app, Context& ctx)
{
    add_step_command(app, ctx, *pipeline::find_step("outliers"));
}

} // namespace colorsurf::cli
