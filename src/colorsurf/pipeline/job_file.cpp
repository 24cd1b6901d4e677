// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/job_file.h"

#include "colorsurf/core/error.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <variant>

namespace colorsurf::pipeline
{

namespace
{

// A value as a message shows it: at most 40 characters of its JSON text.
std::string shown(const nlohmann::json& v)
{
    // A string of the file that is not UTF-8 is shown with U+FFFD, not thrown about.
    const std::string text = v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    return text.size() <= 40 ? text : excerpt(text, 40);
}

// nlohmann keeps the last of two equal keys of an object; a pipeline file that sets one thing
// twice (a pasted line, a careless merge) is refused instead. Watches the parse as its callback.
struct DuplicateKeys
{
    std::vector<std::vector<std::string>> seen; // the keys of each open object
    std::vector<std::string> path;              // the key each open object sits under
    std::string last, parent, twice;

    bool operator()(int, nlohmann::json::parse_event_t event, nlohmann::json& parsed)
    {
        using E = nlohmann::json::parse_event_t;
        if (event == E::object_start)
        {
            path.push_back(last);
            seen.emplace_back();
        }
        else if (event == E::object_end)
        {
            seen.pop_back();
            path.pop_back();
        }
        else if (event == E::key)
        {
            last = parsed.get<std::string>();
            auto& keys = seen.back();
            if (twice.empty() && std::find(keys.begin(), keys.end(), last) != keys.end())
            {
                twice = last;
                parent = path.back();
            }
            keys.push_back(last);
        }
        return true;
    }

    // Throws the error for the first key seen twice, if any.
    void check(std::string_view text, const std::filesystem::path& source) const
    {
        if (twice.empty())
            return;
        // The line: the second "key" after the parent's key (a good guess: the callback is
        // told no offset).
        const std::string quoted_key = nlohmann::json(twice).dump();
        std::size_t at = parent.empty() ? 0 : text.find(nlohmann::json(parent).dump());
        at = at == std::string_view::npos ? 0 : text.find(quoted_key, at);
        at = at == std::string_view::npos ? at : text.find(quoted_key, at + 1);
        throw ParseError(source, at == std::string_view::npos ? 0 : line_of_offset(text, at),
                         "pipeline: " +
                             (parent.empty() ? "step " + excerpt(twice, 40) + " is given twice"
                                             : "step " + excerpt(parent, 40) + " sets " +
                                                   excerpt(twice, 40) + " twice") +
                             " (the keys of a JSON object must differ)");
    }
};

} // namespace

void read_step_params(const nlohmann::json& j, const Step& step, StepParams& params,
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
                             "pipeline: unknown parameter " + excerpt(key, 40) + " of step \"" +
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
                        fail(info, "a number " + describe_limits(info) + ", not " + shown(v));
                    *ref = v.get<double>();
                }
                else if constexpr (std::is_same_v<R, std::uint32_t*>)
                {
                    const bool integer = v.is_number_integer();
                    const long long n = integer ? v.get<long long>() : -1;
                    if (!integer || n < 0 || n > std::numeric_limits<std::uint32_t>::max() ||
                        !within_limits(info, double(n)))
                    {
                        // The field's type bounds it too: say both ends.
                        ParamInfo bounds = info;
                        bounds.min = std::max(info.min, 0.0);
                        bounds.max =
                            std::min(info.max, double(std::numeric_limits<std::uint32_t>::max()));
                        fail(info, std::string(info.odd ? "an odd integer " : "an integer ") +
                                       describe_limits(bounds).substr(info.odd ? 5 : 0) + ", not " +
                                       shown(v));
                    }
                    *ref = std::uint32_t(n);
                }
                else if constexpr (std::is_same_v<R, bool*>)
                {
                    if (!v.is_boolean())
                        fail(info, "true or false, not " + shown(v));
                    *ref = v.get<bool>();
                }
                else if constexpr (std::is_same_v<R, ChoiceRef>)
                {
                    std::string words;
                    for (std::size_t i = 0; i < ref.words.size(); ++i)
                        words += (i ? ", \"" : "\"") + std::string(ref.words[i]) + "\"";
                    const auto w = v.is_string() ? std::find(ref.words.begin(), ref.words.end(),
                                                             v.get<std::string>())
                                                 : ref.words.end();
                    if (w == ref.words.end())
                        fail(info, "one of " + words + ", not " + shown(v));
                    ref.set(std::size_t(w - ref.words.begin()));
                }
                else
                {
                    // A point [x, y, z] or a box [x0, y0, z0, x1, y1, z1]; null unsets it.
                    const std::size_t n = vector_size(f->ref);
                    std::vector<double> values;
                    const bool numbers =
                        v.is_null() || (v.is_array() && v.size() == n &&
                                        std::all_of(v.begin(), v.end(),
                                                    [](const auto& x) { return x.is_number(); }));
                    if (!numbers)
                        fail(info, "null or a list of " + std::to_string(n) + " numbers, not " +
                                       shown(v));
                    for (const auto& x : v)
                        values.push_back(x.get<double>());
                    try
                    {
                        set_vector(f->ref, values, pipeline_name(step.key, info));
                    }
                    catch (const InvalidParameter& e)
                    {
                        throw ParseError(source, 0, std::string("pipeline: ") + e.what());
                    }
                }
            },
            f->ref);
    }
    const auto given = [&](const ParamInfo& info) { return j.contains(std::string(info.key)); };
    drop_default_targets(fields, given);
    try
    {
        apply_conditions(fields, given,
                         [&](const ParamInfo& info) { return pipeline_name(step.key, info); });
    }
    catch (const InvalidParameter& e)
    {
        throw ParseError(source, 0, std::string("pipeline: ") + e.what());
    }
}

namespace
{

// nlohmann's message quotes the text it failed on, in full (a 5,000-digit number).
std::string clipped(std::string_view what)
{
    constexpr std::size_t kMax = 200;
    return what.size() <= kMax ? std::string(what) : std::string(what.substr(0, kMax)) + "...";
}

std::string step_list()
{
    std::string list;
    for (const Step& s : steps())
        list += (list.empty() ? "" : ", ") + std::string(s.key);
    return list;
}

// The key of the formats a job exports: {"export": ["ply", "glb"]}.
constexpr const char* kExport = "export";

std::vector<std::string> read_exports(const nlohmann::json& v, const std::filesystem::path& source)
{
    std::vector<std::string> out;
    if (!v.is_array() || v.empty())
        throw ParseError(source, 0,
                         "pipeline: \"export\" must be a list of file extensions, e.g. "
                         "[\"ply\", \"glb\", \"stl\"]");
    for (const nlohmann::json& e : v)
    {
        if (!e.is_string() || e.get<std::string>().empty())
            throw ParseError(source, 0,
                             "pipeline: \"export\" holds " + excerpt(e.dump(), 40) +
                                 ", not a file extension such as \"ply\"");
        std::string ext = e.get<std::string>();
        if (ext.front() == '.')
            ext.erase(ext.begin());
        if (std::find(out.begin(), out.end(), ext) == out.end())
            out.push_back(ext);
    }
    return out;
}

// The key of a job's levels of detail: {"lod": [0.5, 0.25, 0.1]}.
constexpr const char* kLod = "lod";

std::vector<double> read_lods(const nlohmann::json& v, const std::filesystem::path& source)
{
    std::vector<double> out;
    if (!v.is_array() || v.empty())
        throw ParseError(source, 0,
                         "pipeline: \"lod\" must be a list of fractions of the result's faces, "
                         "each below the one before, e.g. [0.5, 0.25, 0.1]");
    for (const nlohmann::json& e : v)
    {
        const double r = e.is_number() ? e.get<double>() : -1.0;
        if (!(r > 0.0 && r < 1.0) || (!out.empty() && r >= out.back()))
            throw ParseError(source, 0,
                             "pipeline: \"lod\" holds " + excerpt(e.dump(), 40) +
                                 ": each level is a fraction of the result's faces in (0, 1), "
                                 "below the level before it");
        out.push_back(r);
    }
    return out;
}

// The keys beside the steps: the formats the job writes and its levels of detail.
bool is_output_key(std::string_view key)
{
    return key == kExport || key == kLod;
}

void read_output_keys(const nlohmann::json& j, const std::filesystem::path& source, JobParams& p)
{
    if (j.contains(kExport))
        p.exports = read_exports(j[kExport], source);
    if (j.contains(kLod))
        p.lods = read_lods(j[kLod], source);
}

// The ordered form: {"steps": [{"despike": {}}, {"mesh": {}}, {"decimate": {"ratio": 0.2}}]}.
// Exactly the steps listed run, in their order, as often as listed.
JobParams ordered_job(const nlohmann::json& j, const std::filesystem::path& source)
{
    if (j.size() != 1u + (j.contains(kExport) ? 1u : 0u) + (j.contains(kLod) ? 1u : 0u) ||
        !j["steps"].is_array())
        throw ParseError(source, 0,
                         "pipeline: an ordered pipeline is {\"steps\": [{\"STEP\": {...}}, ...]} "
                         "and nothing else but \"export\" and \"lod\"");
    JobParams p;
    p.steps.clear();
    p.ordered = true;
    for (const nlohmann::json& entry : j["steps"])
    {
        const std::size_t n = p.steps.size() + 1;
        if (!entry.is_object() || entry.size() != 1)
            throw ParseError(source, 0,
                             "pipeline: steps[" + std::to_string(n - 1) +
                                 "] must be an object with one key, the step's name (steps: " +
                                 step_list() + ")");
        const std::string& key = entry.begin().key();
        const nlohmann::json& v = entry.begin().value();
        const Step* step = find_step(key);
        if (step == nullptr)
            throw ParseError(source, 0,
                             "pipeline: steps[" + std::to_string(n - 1) + "]: unknown step " +
                                 excerpt(key, 40) + " (steps: " + step_list() + ")");
        StepConfig c{step, true, step->job_defaults ? step->job_defaults() : step->defaults(),
                     true};
        if (v.is_boolean())
            c.enabled = v.get<bool>();
        else if (v.is_object())
            read_step_params(v, *step, c.params, source);
        else
            throw ParseError(source, 0,
                             "pipeline: steps[" + std::to_string(n - 1) + "]: step \"" + key +
                                 "\" must be true, false or an object of parameters");
        p.steps.push_back(std::move(c));
    }
    return p;
}

} // namespace

JobParams parse_job_params(std::string_view json, const std::filesystem::path& source,
                           JobParams base)
{
    nlohmann::json j;
    DuplicateKeys duplicates;
    try
    {
        j = nlohmann::json::parse(json, std::ref(duplicates));
    }
    catch (const nlohmann::json::parse_error& e)
    {
        throw ParseError(source, line_of_offset(json, e.byte),
                         "pipeline: malformed JSON (" + clipped(e.what()) + ")");
    }
    catch (const nlohmann::json::exception& e)
    {
        throw ParseError(source, 0, "pipeline: unreadable JSON (" + clipped(e.what()) + ")");
    }
    if (!j.is_object())
        throw ParseError(source, 1, "pipeline: expected a JSON object with one key per step");
    duplicates.check(json, source);

    if (j.contains("steps"))
    {
        JobParams p = ordered_job(j, source);
        read_output_keys(j, source, p);
        return p;
    }
    JobParams p = std::move(base);
    read_output_keys(j, source, p);
    for (const auto& item : j.items())
    {
        // Named, not bound: lambdas below capture them (clang 14 cannot capture bindings).
        const std::string& key = item.key();
        const nlohmann::json& v = item.value();
        if (is_output_key(key))
            continue;
        const auto c = std::find_if(p.steps.begin(), p.steps.end(),
                                    [&](const StepConfig& s) { return s.step->key == key; });
        if (c == p.steps.end())
            throw ParseError(source, 0,
                             "pipeline: unknown step " + excerpt(key, 40) +
                                 " (steps: " + step_list() + ")");
        if (v.is_boolean())
            c->enabled = v.get<bool>();
        else if (v.is_object())
        {
            c->enabled = true;
            read_step_params(v, *c->step, c->params, source);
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
    if (p.ordered)
    {
        nlohmann::json list = nlohmann::json::array();
        for (const StepConfig& c : p.steps)
            list.push_back({{std::string(c.step->key),
                             c.enabled ? params_to_json(c.params) : nlohmann::json(false)}});
        j = {{"steps", list}};
    }
    else
        for (const StepConfig& c : p.steps)
            j[std::string(c.step->key)] =
                c.enabled ? params_to_json(c.params) : nlohmann::json(false);
    if (!p.exports.empty())
        j[kExport] = p.exports;
    if (!p.lods.empty())
        j[kLod] = p.lods;
    return j;
}

} // namespace colorsurf::pipeline
