// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/job_file.h"

#include "colorsurf/core/error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

namespace colorsurf::pipeline
{

namespace
{

constexpr std::array kFilters{"median", "mean", "gaussian"};
constexpr std::array kMetrics{"l1", "l2", "deltae76"};
constexpr std::array kClosures{"auto", "open", "closed"};

// Reads the parameters of one step from its JSON object, rejecting what it does not know.
class StepReader
{
public:
    StepReader(const nlohmann::json& j, std::string step, const std::filesystem::path& source)
        : j_(j)
        , step_(std::move(step))
        , source_(source)
    {
    }

    void number(const char* key, double& value)
    {
        if (const auto* v = find(key))
        {
            if (!v->is_number() || !std::isfinite(v->get<double>()))
                fail(key, "a finite number");
            value = v->get<double>();
        }
    }
    template <class Int>
    void integer(const char* key, Int& value)
    {
        if (const auto* v = find(key))
        {
            if (!v->is_number_integer() || v->get<long long>() < 0 ||
                v->get<long long>() > static_cast<long long>(std::numeric_limits<Int>::max()))
                fail(key, "a non-negative integer");
            value = static_cast<Int>(v->get<long long>());
        }
    }
    void boolean(const char* key, bool& value)
    {
        if (const auto* v = find(key))
        {
            if (!v->is_boolean())
                fail(key, "true or false");
            value = v->get<bool>();
        }
    }
    template <class Enum, std::size_t N>
    void choice(const char* key, Enum& value, const std::array<const char*, N>& names)
    {
        if (const auto* v = find(key))
        {
            std::string expected;
            for (const char* n : names)
                expected += (expected.empty() ? "\"" : ", \"") + std::string(n) + "\"";
            if (!v->is_string())
                fail(key, expected);
            const auto it = std::find(names.begin(), names.end(), v->get<std::string>());
            if (it == names.end())
                fail(key, expected);
            value = static_cast<Enum>(it - names.begin());
        }
    }
    /// Every key of the step must have been asked for.
    void finish() const
    {
        for (const auto& [key, v] : j_.items())
            if (std::find(known_.begin(), known_.end(), key) == known_.end())
            {
                std::string list;
                for (const auto& k : known_)
                    list += (list.empty() ? "" : ", ") + k;
                throw ParseError(source_, 0,
                                 "pipeline: unknown parameter \"" + key + "\" of step \"" + step_ +
                                     "\" (expected: " + list + ")");
            }
    }

private:
    const nlohmann::json* find(const char* key)
    {
        known_.emplace_back(key);
        const auto it = j_.find(key);
        return it == j_.end() ? nullptr : &*it;
    }
    [[noreturn]] void fail(const char* key, const std::string& expected) const
    {
        throw ParseError(source_, 0, "pipeline: \"" + step_ + "\"." + key + " must be " + expected);
    }

    const nlohmann::json& j_;
    std::string step_;
    const std::filesystem::path& source_;
    std::vector<std::string> known_;
};

} // namespace

JobParams parse_job_params(std::string_view json, const std::filesystem::path& source)
{
    nlohmann::json j;
    try
    {
        j = nlohmann::json::parse(json);
    }
    catch (const nlohmann::json::parse_error& e)
    {
        throw ParseError(source, line_of_offset(json, e.byte),
                         std::string("pipeline: malformed JSON (") + e.what() + ")");
    }
    catch (const nlohmann::json::exception& e)
    {
        throw ParseError(source, 0, std::string("pipeline: unreadable JSON (") + e.what() + ")");
    }
    if (!j.is_object())
        throw ParseError(source, 1, "pipeline: expected a JSON object with one key per step");

    JobParams p;
    // Returns the step's parameter object (empty for true), or nullptr when it is switched off.
    const nlohmann::json empty = nlohmann::json::object();
    auto step = [&](const char* name, bool& enabled) -> const nlohmann::json*
    {
        const auto it = j.find(name);
        if (it == j.end())
            return &empty;
        if (it->is_boolean())
        {
            enabled = it->get<bool>();
            return enabled ? &empty : nullptr;
        }
        if (!it->is_object())
            throw ParseError(source, 0,
                             std::string("pipeline: step \"") + name +
                                 "\" must be true, false or an object of parameters");
        enabled = true;
        return &*it;
    };
    for (const auto& [key, v] : j.items())
    {
        static constexpr std::array steps{"delete_broken_lines", "despike", "smooth", "simplify",
                                          "mesh"};
        if (std::find(steps.begin(), steps.end(), key) == steps.end())
            throw ParseError(source, 0,
                             "pipeline: unknown step \"" + key +
                                 "\" (steps: delete_broken_lines, despike, smooth, simplify, "
                                 "mesh)");
    }
    if (const auto* s = step("delete_broken_lines", p.delete_broken_lines))
    {
        StepReader r(*s, "delete_broken_lines", source);
        r.integer("min_points", p.broken_lines.min_points);
        r.number("min_length", p.broken_lines.min_length);
        r.number("min_share", p.broken_lines.min_share);
        r.finish();
    }
    if (const auto* s = step("despike", p.despike))
    {
        StepReader r(*s, "despike", source);
        r.number("max_angle", p.spikes.max_angle_deg);
        r.number("max_height", p.spikes.max_height);
        r.integer("max_run", p.spikes.max_run);
        r.number("return_factor", p.spikes.return_factor);
        r.finish();
    }
    if (const auto* s = step("smooth", p.smooth))
    {
        StepReader r(*s, "smooth", source);
        r.choice("filter", p.smoothing.filter, kFilters);
        r.integer("window", p.smoothing.window);
        r.integer("iterations", p.smoothing.iterations);
        r.number("sigma", p.smoothing.sigma);
        r.boolean("anti_shrink", p.smoothing.anti_shrink);
        r.number("lambda", p.smoothing.lambda);
        r.number("mu", p.smoothing.mu);
        r.number("max_gap", p.smoothing.max_gap);
        r.finish();
    }
    if (const auto* s = step("simplify", p.simplify))
    {
        StepReader r(*s, "simplify", source);
        r.number("tolerance", p.chord.tolerance);
        r.boolean("color_boundary", p.chord.color.enabled);
        r.choice("color_metric", p.chord.color.metric, kMetrics);
        r.number("tau", p.chord.color.threshold);
        r.boolean("across_lines", p.chord.color.across_lines);
        r.finish();
    }
    if (const auto* s = step("mesh", p.build_mesh))
    {
        StepReader r(*s, "mesh", source);
        r.number("max_edge", p.triangulation.max_edge);
        r.choice("closure", p.triangulation.closure, kClosures);
        r.boolean("organized", p.triangulation.organized);
        constexpr std::array weightings{"unweighted", "area", "angle"};
        r.choice("normals", p.normals, weightings);
        r.finish();
    }
    return p;
}

nlohmann::json to_json(const JobParams& p)
{
    auto on = [](bool enabled, nlohmann::json params)
    { return enabled ? params : nlohmann::json(false); };
    return {
        {"delete_broken_lines",
         on(p.delete_broken_lines, {{"min_points", p.broken_lines.min_points},
                                    {"min_length", p.broken_lines.min_length},
                                    {"min_share", p.broken_lines.min_share}})},
        {"despike", on(p.despike, {{"max_angle", p.spikes.max_angle_deg},
                                   {"max_height", p.spikes.max_height},
                                   {"max_run", p.spikes.max_run},
                                   {"return_factor", p.spikes.return_factor}})},
        {"smooth", on(p.smooth, {{"filter", kFilters[static_cast<std::size_t>(p.smoothing.filter)]},
                                 {"window", p.smoothing.window},
                                 {"iterations", p.smoothing.iterations},
                                 {"sigma", p.smoothing.sigma},
                                 {"anti_shrink", p.smoothing.anti_shrink},
                                 {"lambda", p.smoothing.lambda},
                                 {"mu", p.smoothing.mu},
                                 {"max_gap", p.smoothing.max_gap}})},
        {"simplify",
         on(p.simplify, {{"tolerance", p.chord.tolerance},
                         {"color_boundary", p.chord.color.enabled},
                         {"color_metric", kMetrics[static_cast<std::size_t>(p.chord.color.metric)]},
                         {"tau", p.chord.color.threshold},
                         {"across_lines", p.chord.color.across_lines}})},
        {"mesh", on(p.build_mesh,
                    {{"max_edge", p.triangulation.max_edge},
                     {"closure", kClosures[static_cast<std::size_t>(p.triangulation.closure)]},
                     {"organized", p.triangulation.organized},
                     {"normals", std::string(mesh::to_string(p.normals))}})},
    };
}

} // namespace colorsurf::pipeline
