// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/step.h"

#include "colorsurf/pipeline/steps/steps.h"

#include <algorithm>
#include <cmath>
#include <limits>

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
                else if constexpr (kIsVectorRef<R>)
                {
                    if (*ref) // unset: left out, so the file reads back unset
                        j[key] = vector_values(f.ref);
                }
                else
                    j[key] = *ref;
            },
            f.ref);
    }
    return j;
}

TriMesh lend_mesh(JobState& state)
{
    if (!state.faces)
        throw InvalidInput("lend_mesh: the job has no mesh");
    TriMesh mesh;
    move_shared_channels(mesh, state.cloud);
    mesh.origin = state.cloud.origin;
    mesh.faces = std::move(*state.faces);
    state.faces->clear();
    return mesh;
}

namespace
{

// Whether the vertices are points of the lent cloud (`points` of them), each once, in the
// order they had.
bool kept_in_order(std::span<const std::uint32_t> birth, std::size_t points)
{
    for (std::size_t v = 0; v < birth.size(); ++v)
        if (birth[v] >= points || (v > 0 && birth[v] <= birth[v - 1]))
            return false;
    return true;
}

} // namespace

void return_mesh(JobState& state, TriMesh&& mesh, std::span<const std::uint32_t> birth)
{
    ScanCloud& cloud = state.cloud;
    const std::size_t lent = cloud.line_offsets.back(); // the points lend_mesh took
    if (birth.empty() && mesh.vertex_count() != lent)
        throw InvalidInput("return_mesh: " + std::to_string(mesh.vertex_count()) +
                           " vertices for the " + std::to_string(lent) +
                           " points lent, and no birth indices");
    if (!birth.empty() && birth.size() != mesh.vertex_count())
        throw InvalidInput("return_mesh: " + std::to_string(birth.size()) + " birth indices for " +
                           std::to_string(mesh.vertex_count()) + " vertices");
    if (!birth.empty())
    {
        ScanCloud lines;
        lines.mode = cloud.mode;
        lines.origin = cloud.origin;
        if (kept_in_order(birth, lent))
        {
            // select_points carries the lines and their breaks; the positions are placeholders,
            // replaced by the mesh's below.
            cloud.positions.assign(lent, Vec3f::Zero());
            Keep keep(lent, 0);
            for (const std::uint32_t b : birth)
                keep[b] = 1;
            lines = select_points(cloud, keep);
        }
        cloud = std::move(lines); // else one line: new vertices are on no scan line
    }
    move_shared_channels(cloud, mesh);
    if (cloud.line_offsets.back() != cloud.size())
    {
        cloud.line_offsets = {0};
        cloud.end_line();
    }
    state.faces = std::move(mesh.faces);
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
        organize_step(),
        transform_step(),
        delete_region_step(),
        outliers_step(),
        planes_step(),
        delete_broken_lines_step(),
        despike_step(),
        smooth_step(),
        fit_step(),
        simplify_step(),
        mesh_step(),
        reconstruct_step(),
        smooth_mesh_step(),
        subdivide_step(),
        decimate_step(),
        fill_holes_step(),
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

namespace colorsurf::pipeline
{

namespace
{

nlohmann::json field_json(const ParamField& f, const Step& step)
{
    const ParamInfo& info = f.info;
    nlohmann::json j = {{"key", info.key},
                        {"help", info.help},
                        {"pipeline_key", pipeline_name(step.key, info)},
                        {"unit", to_word(info.unit)}};
    std::visit(
        [&](const auto& ref)
        {
            using R = std::decay_t<decltype(ref)>;
            if constexpr (std::is_same_v<R, ChoiceRef>)
            {
                j["type"] = "choice";
                j["default"] = ref.words[ref.get()];
                j["words"] = std::vector<std::string_view>(ref.words.begin(), ref.words.end());
                j["word_help"] = std::vector<std::string_view>(ref.help.begin(), ref.help.end());
            }
            else if constexpr (std::is_same_v<R, bool*>)
            {
                j["type"] = "bool";
                j["default"] = *ref;
            }
            else if constexpr (kIsVectorRef<R>)
            {
                // The numbers as typed (a point, a box, a quaternion, a matrix row by row);
                // null: unset (none, or from the data).
                j["type"] = vector_type(f.ref);
                j["size"] = vector_size(f.ref);
                j["default"] = *ref ? nlohmann::json(vector_values(f.ref)) : nlohmann::json();
            }
            else
            {
                j["type"] = std::is_same_v<R, double*> ? "number" : "integer";
                j["default"] = *ref;
                // JSON holds no infinity: an open end is left out.
                const double low = std::is_same_v<R, double*> ? info.min : std::max(info.min, 0.0);
                if (std::isfinite(low))
                    j["min"] = low;
                if (std::isfinite(info.max))
                    j["max"] = info.max;
                else if (std::is_same_v<R, std::uint32_t*>)
                    j["max"] = std::numeric_limits<std::uint32_t>::max();
                j["min_open"] = info.min_open;
                j["max_open"] = info.max_open;
                j["odd"] = info.odd;
                if (info.soft_max > 0.0)
                    j["soft_max"] = info.soft_max;
                j["derived_at_zero"] = info.zero_derived;
                j["target"] = info.target;
            }
        },
        f.ref);
    if (!info.applies.empty())
    {
        const Condition c = parse_condition(info.applies);
        j["applies"] = {{"key", c.key}, {"words", c.words}};
    }
    return j;
}

} // namespace

nlohmann::json registry_json()
{
    nlohmann::json list = nlohmann::json::array();
    for (const Step& step : steps())
    {
        StepParams params = step.defaults();
        const std::vector<ParamField> fields = params.fields();
        nlohmann::json fj = nlohmann::json::array();
        for (const ParamField& f : fields)
            fj.push_back(field_json(f, step));
        nlohmann::json s = {{"key", step.key},
                            {"title", step.title},
                            {"summary", step.summary},
                            {"details", step.details},
                            {"on_by_default", step.on_by_default},
                            {"needs_lines", step.needs_lines},
                            {"needs_mesh", step.needs_mesh},
                            {"makes_mesh", step.makes_mesh},
                            {"keeps_points", step.keeps_points},
                            {"moves_whole", step.moves_whole},
                            {"deletes", step.deletes},
                            {"fields", fj}};
        if (step.job_defaults)
            s["job_defaults"] = params_to_json(step.job_defaults());
        list.push_back(std::move(s));
    }
    return {{"steps", list},
            {"units", std::vector<std::string_view>(kWordsOf<Unit>.begin(), kWordsOf<Unit>.end())},
            {"unit_help",
             std::vector<std::string_view>(kWordHelpOf<Unit>.begin(), kWordHelpOf<Unit>.end())}};
}

} // namespace colorsurf::pipeline
