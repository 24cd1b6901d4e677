// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/job_file.h"

#include "colorsurf/core/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <variant>

namespace colorsurf::pipeline
{

namespace
{

// Reads the parameters of one step from its JSON object into `params`, rejecting what it does
// not know, values of the wrong type and values out of their limits.
void read_step(const nlohmann::json& j, const Step& step, StepParams& params,
               const std::filesystem::path& source)
{
    std::vector<ParamField> fields = params.fields();
    auto fail = [&](const ParamInfo& info, const std::string& expected)
    {
        throw ParseError(source, 0,
                         "pipeline: " + pipeline_name(step.key, info) + " must be " + expected);
    };
    for (const auto& item : j.items())
    {
        // Named, not bound: lambdas below capture them (clang 14 cannot capture bindings).
        const std::string& key = item.key();
        const nlohmann::json& v = item.value();
        const auto f = std::find_if(fields.begin(), fields.end(),
                                    [&](const ParamField& p) { return p.info.key == key; });
        if (f == fields.end())
        {
            std::string list;
            for (const ParamField& p : fields)
                list += (list.empty() ? "" : ", ") + std::string(p.info.key);
            throw ParseError(source, 0,
                             "pipeline: unknown parameter \"" + key + "\" of step \"" +
                                 std::string(step.key) + "\" (expected: " + list + ")");
        }
        const ParamInfo& info = f->info;
        std::visit(
            [&](auto& ref)
            {
                using R = std::decay_t<decltype(ref)>;
                if constexpr (std::is_same_v<R, double*>)
                {
                    if (!v.is_number() || !within_limits(info, v.get<double>()))
                        fail(info, "a number " + describe_limits(info));
                    *ref = v.get<double>();
                }
                else if constexpr (std::is_same_v<R, std::uint32_t*>)
                {
                    const bool integer = v.is_number_integer();
                    const long long n = integer ? v.get<long long>() : -1;
                    if (!integer || n < 0 || n > std::numeric_limits<std::uint32_t>::max() ||
                        !within_limits(info, double(n)))
                        fail(info, "an integer " + (std::isfinite(info.min) || info.odd
                                                        ? describe_limits(info)
                                                        : std::string(">= 0")));
                    *ref = std::uint32_t(n);
                }
                else if constexpr (std::is_same_v<R, bool*>)
                {
                    if (!v.is_boolean())
                        fail(info, "true or false");
                    *ref = v.get<bool>();
                }
                else
                {
                    std::string words;
                    for (std::size_t i = 0; i < ref.words.size(); ++i)
                        words += (i ? ", \"" : "\"") + std::string(ref.words[i]) + "\"";
                    const auto w = v.is_string() ? std::find(ref.words.begin(), ref.words.end(),
                                                             v.get<std::string>())
                                                 : ref.words.end();
                    if (w == ref.words.end())
                        fail(info, "one of " + words);
                    ref.set(std::size_t(w - ref.words.begin()));
                }
            },
            f->ref);
    }
    drop_default_targets(fields,
                         [&](const ParamInfo& info) { return j.contains(std::string(info.key)); });
}

} // namespace

JobParams parse_job_params(std::string_view json, const std::filesystem::path& source,
                           JobParams base)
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

    JobParams p = std::move(base);
    for (const auto& item : j.items())
    {
        // Named, not bound: lambdas below capture them (clang 14 cannot capture bindings).
        const std::string& key = item.key();
        const nlohmann::json& v = item.value();
        const auto c = std::find_if(p.steps.begin(), p.steps.end(),
                                    [&](const StepConfig& s) { return s.step->key == key; });
        if (c == p.steps.end())
        {
            std::string list;
            for (const StepConfig& s : p.steps)
                list += (list.empty() ? "" : ", ") + std::string(s.step->key);
            throw ParseError(source, 0,
                             "pipeline: unknown step \"" + key + "\" (steps: " + list + ")");
        }
        if (v.is_boolean())
            c->enabled = v.get<bool>();
        else if (v.is_object())
        {
            c->enabled = true;
            read_step(v, *c->step, c->params, source);
        }
        else
            throw ParseError(source, 0,
                             "pipeline: step \"" + key +
                                 "\" must be true, false or an object of parameters");
        c->chosen = true;
    }
    return p;
}

nlohmann::json to_json(const JobParams& p)
{
    nlohmann::json j = nlohmann::json::object();
    for (const StepConfig& c : p.steps)
        j[std::string(c.step->key)] = c.enabled ? params_to_json(c.params) : nlohmann::json(false);
    return j;
}

} // namespace colorsurf::pipeline
