// SPDX-License-Identifier: MIT
// A registered step as a command: IN OUT, one flag per parameter field, run through
// pipeline::run_step (the same path as the step in `colorsurf process`).
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/io/file.h"
#include "colorsurf/pipeline/delete.h"
#include "colorsurf/pipeline/pipeline.h"
#include "common.h"

#include <algorithm>
#include <deque>
#include <fmt/format.h>
#include <memory>

namespace colorsurf::cli
{

std::string flag_of(const ParamInfo& info)
{
    if (!info.flag.empty())
        return std::string(info.flag);
    std::string flag = "--" + std::string(info.key);
    std::replace(flag.begin(), flag.end(), '_', '-');
    return flag;
}

CLI::Validator limits_check(const ParamInfo& info)
{
    return CLI::Validator(
        [info](const std::string& text)
        {
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            if (end == text.c_str() || *end != '\0' || !within_limits(info, v))
                return "must be " + describe_limits(info) + ", not " +
                       (text.size() <= 40 ? text : excerpt(text, 40));
            return std::string();
        },
        describe_limits(info));
}

std::string command_name(const pipeline::Step& step)
{
    std::string name(step.key);
    std::replace(name.begin(), name.end(), '_', '-');
    return name;
}

void add_param_flags(CLI::App& cmd, std::vector<ParamField>& fields,
                     std::deque<std::string>& choices)
{
    for (ParamField& f : fields)
    {
        const ParamInfo info = f.info;
        if (info.flag == "-")
            continue;
        const std::string flag = flag_of(info);
        std::string help(info.help);
        auto limits = [info](CLI::Option* o)
        {
            o->check(limits_check(info));
            if (!info.zero_derived)
                o->capture_default_str();
        };
        std::visit(
            [&](auto& ref)
            {
                using R = std::decay_t<decltype(ref)>;
                if constexpr (std::is_same_v<R, bool*>)
                    // A flag switches its field away from the default: "--no-grid" off.
                    cmd.add_flag_callback(
                        flag, [field = ref, to = !*ref] { *field = to; },
                        *ref && !info.flag_help.empty() ? std::string(info.flag_help) : help);
                else if constexpr (std::is_same_v<R, ChoiceRef>)
                {
                    std::string& value = choices.emplace_back(ref.words[ref.get()]);
                    std::vector<std::string> words(ref.words.begin(), ref.words.end());
                    std::string list;
                    for (std::size_t i = 0; i < words.size(); ++i)
                        list += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i];
                    cmd.add_option(flag, value, help + ": " + list)
                        ->check(CLI::IsMember(words, CLI::ignore_case))
                        ->capture_default_str()
                        ->each(
                            [ref, words](const std::string& v)
                            {
                                for (std::size_t i = 0; i < words.size(); ++i)
                                    if (CLI::detail::to_lower(words[i]) == CLI::detail::to_lower(v))
                                        ref.set(i);
                            });
                }
                else if constexpr (std::is_same_v<R, double*> || std::is_same_v<R, std::uint32_t*>)
                    limits(cmd.add_option(flag, *ref, help));
                else
                {
                    const std::size_t n = vector_size(f.ref);
                    cmd.add_option_function<std::vector<double>>(
                           flag,
                           [field = f.ref, flag](const std::vector<double>& v)
                           {
                               try
                               {
                                   set_vector(field, v, flag);
                               }
                               catch (const InvalidParameter& e)
                               {
                                   throw CLI::ValidationError(e.what());
                               }
                           },
                           help + " (" + std::string(vector_form(f.ref)) + ")")
                        ->delimiter(',')
                        ->expected(int(n));
                }
            },
            f.ref);
    }
}

void check_removed_path(const std::string& in, const std::string& out, const std::string& removed,
                        const Context& ctx)
{
    io::format_of(removed); // an unsupported type fails before the work
    if (!ctx.in_place)
        io::check_not_same_file(in, removed);
    std::error_code ec1, ec2;
    const auto a = std::filesystem::weakly_canonical(out, ec1);
    const auto b = std::filesystem::weakly_canonical(removed, ec2);
    if (!ec1 && !ec2 && a == b)
        throw CLI::ValidationError("--removed", "names OUT (" + out + "): give another file");
}

CLI::App* add_step_command(CLI::App& app, Context& ctx, const pipeline::Step& step,
                           StepCommandHooks hooks)
{
    auto* cmd = app.add_subcommand(command_name(step), std::string(step.summary));
    struct Options
    {
        std::string in, out;
        std::string removed; // --removed: a deleting step's deleted points
        pipeline::StepParams params;
        std::vector<ParamField> fields;
        std::deque<std::string> choices; // storage of the enum flags' words
    };
    auto o = std::make_shared<Options>();
    o->params = step.defaults();
    o->fields = o->params.fields();
    cmd->add_option("IN", o->in, step.needs_mesh ? "Input mesh" : "Input scan")->required();
    cmd->add_option("OUT", o->out,
                    step.makes_mesh || step.needs_mesh
                        ? "Output mesh (.ply .obj .stl .off .wrl .gltf .glb)"
                    : step.keeps_points ? "Output (.igs .dxf: the B-splines; else evaluated)"
                                        : "Output scan")
        ->required();
    if (!step.details.empty())
        cmd->footer(std::string(step.details));
    add_param_flags(*cmd, o->fields, o->choices);
    if (step.deletes)
        cmd->add_option("--removed", o->removed,
                        "Also write the points deleted, with every channel and their scan lines, "
                        "to this scan file (written with OUT, or neither)");
    if (hooks.flags)
        hooks.flags(*cmd);
    add_common_flags(*cmd, ctx, true);
    cmd->callback(
        [&ctx, &step, o, hooks, cmd]
        {
            const auto given = [cmd](const ParamInfo& info)
            { return cmd->count(flag_of(info)) > 0; };
            drop_default_targets(o->fields, given);
            apply_conditions(o->fields, given, flag_of); // --radius: the radius test
            io::format_of(o->out); // an unsupported output type fails before the work
            if (!ctx.in_place)
                io::check_not_same_file(o->in, o->out);
            if (!o->removed.empty())
                check_removed_path(o->in, o->out, o->removed, ctx);
            io::Geometry g = read_input(o->in, ctx);
            require_points(g, o->in);
            pipeline::JobState state;
            if (step.needs_mesh)
            {
                if (g.faces.empty())
                    throw InvalidInput(o->in + ": " + std::string(step.key) +
                                       " works on a mesh, and this file has no faces");
                state.faces = std::move(g.faces);
            }
            else if (step.moves_whole && !g.faces.empty())
                state.faces = std::move(g.faces); // moved with their points
            else if (!g.faces.empty())
                ctx.diagnostics.warn(o->in + ": " + std::to_string(g.faces.size()) + " faces " +
                                     (step.makes_mesh ? "replaced by the new mesh"
                                                      : "dropped (the step works on scan points)"));
            state.cloud = std::move(g.points);
            // Found before anything is removed and written with the result, so a later step (the
            // mesh) tells what this one removed from a real gap.
            if (step.needs_lines)
                ensure_line_breaks(state.cloud);
            const std::size_t input_lines = state.cloud.line_count();
            if (hooks.adjust)
                hooks.adjust(o->params);
            pipeline::JobState before; // a copy, for a write hook that asks for it
            if (hooks.keep_input && hooks.keep_input())
                before = state;
            ScanCloud input; // the points before a deleting step, for --removed
            if (!o->removed.empty())
                input = state.cloud;
            Keep kept;
            pipeline::StepContext sctx;
            sctx.name = [](std::string_view, const ParamInfo& info) { return flag_of(info); };
            pipeline::StepReport r = [&]
            {
                const ProgressBar bar(ctx);
                sctx.progress = bar.get();
                try
                {
                    return pipeline::run_step(step, state, o->params, sctx, &kept);
                }
                catch (const TooLarge& e)
                {
                    throw usage_error(e); // a flag's value: exit 1
                }
            }();
            for (const auto& w : r.warnings)
                ctx.diagnostics.warn(o->in + ": " + w);
            nlohmann::json j =
                counts(r.input_points, r.output_points, r.input_faces, r.output_faces, r.ms);
            j["params"] = r.params;
            j.update(r.extra);
            std::string text =
                step.makes_mesh
                    ? fmt::format("{}: {} points in {} lines -> {} triangles ({:.1f} ms) -> {}\n",
                                  command_name(step), r.input_points, input_lines, r.output_faces,
                                  r.ms, o->out)
                    : fmt::format("{}: {} -> {} points ({} removed), {} -> {} lines ({:.1f} ms) "
                                  "-> {}\n",
                                  command_name(step), r.input_points, r.output_points,
                                  r.input_points - std::min(r.input_points, r.output_points),
                                  input_lines, state.cloud.line_count(), r.ms, o->out);
            if (hooks.write)
                hooks.write(state, o->params, before, o->in, o->out, j, text);
            else if (!o->removed.empty())
            {
                const ScanCloud removed = pipeline::removed_points(input, kept);
                io::CommitGroup outputs; // OUT and the removed points together, or neither
                write_output(state.cloud, state.face_span(), o->out, o->in, ctx);
                write_output(removed, {}, o->removed, o->in, ctx);
                outputs.commit();
                j["removed_file"] = {{"path", o->removed},
                                     {"points", removed.size()},
                                     {"lines", removed.line_count()}};
                text += fmt::format("  {} removed points in {} lines -> {}\n", removed.size(),
                                    removed.line_count(), o->removed);
            }
            else
                write_output(state.cloud, state.face_span(), o->out, o->in, ctx);
            if (hooks.report)
                hooks.report(r, state, j, text);
            finish(ctx, j, text);
        });
    return cmd;
}

} // namespace colorsurf::cli
