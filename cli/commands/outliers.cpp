// SPDX-License-Identifier: MIT
// colorsurf outliers IN OUT: the registered "outliers" step; the method follows from the flags
// given (--radius or --min-neighbors: radius) unless --method says it.
#include "colorsurf/pipeline/steps/outliers.h"

#include "../common.h"

#include <memory>

namespace colorsurf::cli
{

void add_outliers(CLI::App& app, Context& ctx)
{
    auto command = std::make_shared<CLI::App*>(nullptr);
    StepCommandHooks hooks;
    hooks.flags = [command](CLI::App& cmd)
    {
        *command = &cmd;
        for (const char* r : {"--radius", "--min-neighbors"})
            for (const char* s : {"--k", "--std"})
                cmd.get_option(r)->excludes(cmd.get_option(s));
    };
    hooks.adjust = [command](pipeline::StepParams& params)
    {
        const CLI::App& cmd = **command;
        auto& p = params.as<pipeline::OutlierStepParams>();
        if (cmd.get_option("--method")->count() == 0 &&
            (cmd.get_option("--radius")->count() > 0 ||
             cmd.get_option("--min-neighbors")->count() > 0))
            p.method = pipeline::OutlierMethod::Radius;
    };
    add_step_command(app, ctx, *pipeline::find_step("outliers"), std::move(hooks));
}

} // namespace colorsurf::cli
