// SPDX-License-Identifier: MIT
// What the registered steps share.
#include "colorsurf/pipeline/steps/steps.h"

#include <cstdio>

namespace colorsurf::pipeline
{

std::string param_names(const StepContext& ctx, std::string_view step, StepParams params,
                        std::initializer_list<std::string_view> keys)
{
    std::string out;
    for (const std::string_view key : keys)
        for (const ParamField& f : params.fields())
            if (f.info.key == key)
                out += (out.empty() ? "" : ", ") + ctx.name(step, f.info);
    return out;
}

std::string removal_warning(std::string_view step, std::size_t input_points,
                            std::size_t output_points, std::string_view check)
{
    if (input_points == 0 || output_points >= input_points)
        return {};
    const std::size_t removed = input_points - output_points;
    const double share = double(removed) / double(input_points);
    if (share <= kRemovalWarningShare)
        return {};
    char percent[32];
    std::snprintf(percent, sizeof percent, "%.1f", 100.0 * share);
    return std::string(step) + " removed " + percent + " % of the points (" +
           std::to_string(removed) + " of " + std::to_string(input_points) +
           "): more than cleaning should; check " + std::string(check);
}

} // namespace colorsurf::pipeline
