// SPDX-License-Identifier: MIT
// colorsurf decimate: the registered step as a command, and --lod, a chain of levels of detail
// in one run (thesis Fig 4.12), each decimated from the one before.
#include "colorsurf/pipeline/steps/decimate.h"

#include "../common.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/gltf.h"
#include "colorsurf/pipeline/pipeline.h"

#include <cmath>
#include <fmt/format.h>
#include <memory>

namespace colorsurf::cli
{
namespace
{

void check_levels(const std::vector<double>& ratios)
{
    for (std::size_t i = 0; i < ratios.size(); ++i)
    {
        if (!(ratios[i] > 0.0 && ratios[i] <= 1.0))
            throw CLI::ValidationError(
                "--lod", fmt::format("level {} is {}; each level is a fraction of the input's "
                                     "faces, in (0, 1]",
                                     i + 1, ratios[i]));
        if (i > 0 && !(ratios[i] < ratios[i - 1]))
            throw CLI::ValidationError(
                "--lod", fmt::format("level {} ({}) is not below level {} ({}); the levels go "
                                     "from fine to coarse",
                                     i + 1, ratios[i], i, ratios[i - 1]));
    }
}

} // namespace

void add_decimate(CLI::App& app, Context& ctx)
{
    auto ratios = std::make_shared<std::vector<double>>();
    StepCommandHooks hooks;
    hooks.flags = [ratios](CLI::App& cmd)
    {
        cmd.add_option_function<std::vector<double>>(
               "--lod",
               [ratios, &cmd](const std::vector<double>& levels)
               {
                   // Usage errors, before any input is read.
                   if (cmd.count("--faces") > 0 || cmd.count("--ratio") > 0)
                       throw CLI::ValidationError(
                           "--lod",
                           "the levels replace --faces and --ratio: give one or the other");
                   check_levels(levels);
                   *ratios = levels;
               },
               "Levels of detail, fractions of the input's faces from fine to coarse "
               "(0.5,0.25,0.1): OUT's NAME_lod1.EXT, NAME_lod2.EXT, ..., each from the "
               "one before. OUT itself is written only as a .glb or .gltf: all the levels as "
               "nodes (MSFT_lod)")
            ->delimiter(',');
    };
    hooks.adjust = [ratios](pipeline::StepParams& params)
    {
        if (ratios->empty())
            return;
        auto& p = params.as<pipeline::DecimateStepParams>().decimate;
        p.ratio = ratios->front();
        p.faces = 0;
    };
    hooks.keep_input = [ratios] { return !ratios->empty(); };
    hooks.write = [ratios, &ctx](pipeline::JobState& state, const pipeline::StepParams& params,
                                 const pipeline::JobState& before, const std::string& in,
                                 const std::string& out, nlohmann::json& j, std::string& text)
    {
        if (ratios->empty())
        {
            write_output(state.cloud, *state.faces, out, in, ctx);
            return;
        }
        if (!ctx.in_place)
            io::check_not_same_file(in, out);
        const TriMesh original = to_tri_mesh(before.cloud, *before.faces);
        const std::filesystem::path out_path(out);
        const io::Format format = io::format_of(out_path);
        const bool gltf = format == io::Format::Glb || format == io::Format::Gltf;
        // Level 1 is the step's result, compared with the input already; each further one is
        // decimated from the one before and compared with the input too.
        const auto& step = params.as<pipeline::DecimateStepParams>();
        std::vector<std::uint32_t> counts;
        for (std::size_t k = 1; k < ratios->size(); ++k)
            counts.push_back(static_cast<std::uint32_t>(
                std::ceil((*ratios)[k] * double(original.face_count()))));
        std::vector<pipeline::DecimatedLevel> further = [&]
        {
            const ProgressBar bar(ctx);
            return pipeline::decimate_levels(state, counts, step.decimate,
                                             step.quality ? &original : nullptr, {}, bar.get());
        }();
        io::CommitGroup group; // every level written, or none
        std::vector<io::GltfMesh> meshes;
        nlohmann::json lod = nlohmann::json::array();
        text.clear();
        for (std::size_t k = 0; k < ratios->size(); ++k)
        {
            nlohmann::json level;
            const pipeline::JobState& levelled = k == 0 ? state : further[k - 1].state;
            if (k == 0)
            {
                for (const char* key : {"hausdorff", "mean_distance", "a_to_b", "b_to_a",
                                        "color_error", "color_error_delta_e"})
                    if (j.contains(key))
                        level[key] = j[key];
            }
            else
            {
                for (const auto& w : further[k - 1].warnings)
                    ctx.diagnostics.warn(in + ": level " + std::to_string(k + 1) + ": " + w);
                if (further[k - 1].compare)
                    level = pipeline::to_json(*further[k - 1].compare);
            }
            const std::vector<Face>& faces = *levelled.faces;
            const auto path = level_path(out_path, k + 1);
            write_output(levelled.cloud, faces, path, in, ctx);
            level["file"] = path.string();
            level["ratio"] = (*ratios)[k];
            level["output_points"] = levelled.cloud.size();
            level["output_faces"] = faces.size();
            text += fmt::format(
                "decimate: level {}: {} -> {} faces{} -> {}\n", k + 1, original.face_count(),
                faces.size(),
                level.contains("hausdorff")
                    ? fmt::format(", Hausdorff {:.6g}", level["hausdorff"].get<double>())
                    : std::string(),
                path.string());
            lod.push_back(std::move(level));
            meshes.push_back({levelled.cloud, faces, fmt::format("lod{}", k + 1)});
        }
        if (gltf)
        {
            write_gltf_levels(meshes, out_path, in, ctx);
            text += fmt::format("decimate: {} levels as nodes -> {}\n", meshes.size(), out);
        }
        if (!further.empty())
            state = std::move(further.back().state); // the command's result: the last level
        group.commit();
        j["lod"] = std::move(lod);
    };
    add_step_command(app, ctx, *pipeline::find_step("decimate"), std::move(hooks));
}

} // namespace colorsurf::cli
