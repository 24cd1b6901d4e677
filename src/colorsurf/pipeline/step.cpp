// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/step.h"

#include "colorsurf/pipeline/steps/steps.h"

#include <algorithm>

namespace colorsurf::pipeline
{

nlohmann::json params_to_json(StepParams params)
{
    nlohmann::json j = nlohmann::json::object();
    const std::vector<ParamField> fields = params.fields();
    for (const ParamField& f : fields)
    {
        if (!condition_holds(fields, f))
            continue; // a field of another method: read back, it would select that method
        const std::string key(f.info.key);
        std::visit(
            [&](const auto& ref)
            {
                using R = std::decay_t<decltype(ref)>;
                if constexpr (std::is_same_v<R, ChoiceRef>)
                    j[key] = std::string(ref.words[ref.get()]);
                else
                    j[key] = *ref;
            },
            f.ref);
    }
    return j;
}

std::string pipeline_name(std::string_view step, const ParamInfo& info)
{
    return std::string(step) + "." + std::string(info.key);
}

bool needs_lines(const Step& step, const StepParams& params)
{
    return step.lines_needed ? step.lines_needed(params) : step.needs_lines;
}

const std::vector<Step>& steps()
{
    // The registration: one line per step, in the order the job runs them.
    // clang-format off
    static const std::vector<Step> registry{
        outliers_step(),
        delete_broken_lines_step(),
        despike_step(),
        smooth_step(),
        fit_step(),
        simplify_step(),
        mesh_step(),
        smooth_mesh_step(),
        subdivide_step(),
        decimate_step(),
        flip_normals_step(),
    };
    // clang-format on
    return registry;
}

const Step* find_step(std::string_view key)
{
    const auto& all = steps();
    const auto it =
        std::find_if(all.begin(), all.end(), [&](const Step& s) { return s.key == key; });
    return it == all.end() ? nullptr : &*it;
}

} // namespace colorsurf::pipeline
