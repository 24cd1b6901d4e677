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

void cloud_from_kept(JobState& state, std::span<const std::uint32_t> kept)
{
    const TriMesh& m = *state.mesh;
    if (kept.size() != m.vertex_count() || state.cloud.size() < kept.size())
        return cloud_from_mesh(state);
    Keep keep(state.cloud.size(), 0);
    for (const std::uint32_t v : kept)
    {
        if (v >= state.cloud.size())
            return cloud_from_mesh(state);
        keep[v] = 1;
    }
    ScanCloud cloud = select_points(state.cloud, keep);
    cloud.positions = m.positions;
    cloud.colors = m.colors;
    cloud.normals = m.normals;
    cloud.intensity = m.intensity;
    state.cloud = std::move(cloud);
}

void cloud_from_mesh(JobState& state)
{
    const ScanMode mode = state.cloud.mode;
    state.cloud = to_scan_cloud(*state.mesh);
    state.cloud.mode = mode;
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
