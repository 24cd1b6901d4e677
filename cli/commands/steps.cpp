// SPDX-License-Identifier: MIT
// colorsurf steps: the registry of steps as the fronts see it (pipeline::registry_json): each
// step, what it needs and makes, and every field with its type, default, limits, unit and the
// method it applies to. --json prints all of it, for a front that builds its panels from it.
#include "../common.h"
#include "colorsurf/pipeline/step.h"

#include <fmt/format.h>

namespace colorsurf::cli
{

void add_steps(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "steps", "List the registered steps and their parameters (--json: all their metadata)");
    add_common_flags(*cmd, ctx, false);
    cmd->callback(
        [&ctx]
        {
            const nlohmann::json j = pipeline::registry_json();
            std::string text;
            for (const nlohmann::json& s : j["steps"])
            {
                text += fmt::format("{} ({}): {}\n", s["key"].get<std::string>(),
                                    s["on_by_default"].get<bool>() ? "on in the job" : "off",
                                    s["summary"].get<std::string>());
                for (const nlohmann::json& f : s["fields"])
                {
                    text +=
                        fmt::format("  {} = {} [{}{}]: {}\n", f["key"].get<std::string>(),
                                    f["default"].dump(), f["type"].get<std::string>(),
                                    f["unit"] == "none" ? "" : ", " + f["unit"].get<std::string>(),
                                    f["help"].get<std::string>());
                    for (std::size_t w = 0; w < f.value("words", nlohmann::json()).size(); ++w)
                        text += fmt::format("      {}: {}\n", f["words"][w].get<std::string>(),
                                            f["word_help"][w].get<std::string>());
                }
            }
            finish(ctx, j, text);
        });
}

} // namespace colorsurf::cli
