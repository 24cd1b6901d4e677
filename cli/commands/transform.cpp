// SPDX-License-Identifier: MIT
// colorsurf transform IN OUT: the registered "transform" step plus --pose FILE (a matrix file, a
// Stanford .conf entry or tx ty tz qx qy qz qw).
#include "../common.h"
#include "colorsurf/io/pose.h"
#include "colorsurf/pipeline/pipeline.h"

#include <memory>

namespace colorsurf::cli
{

void add_transform(CLI::App& app, Context& ctx)
{
    struct Options
    {
        std::string pose, entry;
        CLI::App* cmd = nullptr;
    };
    auto o = std::make_shared<Options>();
    StepCommandHooks hooks;
    hooks.flags = [o](CLI::App& cmd)
    {
        o->cmd = &cmd;
        auto* pose = cmd.add_option("--pose", o->pose,
                                    "Move by the pose in this file: a 4x4 matrix row by row (as "
                                    "CloudCompare writes it), a Stanford .conf (the entry of IN's "
                                    "file name) or tx ty tz qx qy qz qw");
        pose->excludes("--matrix")->excludes("--translation")->excludes("--quaternion");
        cmd.add_option("--pose-entry", o->entry, "The .conf entry to use (default: IN's file name)")
            ->needs(pose);
    };
    hooks.adjust = [o](pipeline::StepParams& params)
    {
        if (o->pose.empty())
            return;
        // IN's name picks the entry of a .conf that has several, unless --pose-entry says.
        const Mat4d pose =
            o->entry.empty()
                ? io::read_pose_of(o->pose, o->cmd->get_option("IN")->as<std::string>())
                : io::read_pose(o->pose, o->entry);
        for (const ParamField& f : params.fields())
            if (f.info.key == "matrix")
            {
                std::vector<double> rows;
                for (int r = 0; r < 4; ++r)
                    for (int c = 0; c < 4; ++c)
                        rows.push_back(pose(r, c));
                set_vector(f.ref, rows, "--pose");
            }
    };
    add_step_command(app, ctx, *pipeline::find_step("transform"), std::move(hooks));
}

} // namespace colorsurf::cli
