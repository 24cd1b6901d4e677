// SPDX-License-Identifier: MIT
// colorsurf merge IN... OUT: several scans (or meshes) into one file, each keeping its scan
// lines, placed by a Stanford .conf when one is given.
#include "../common.h"
#include "colorsurf/core/transform.h"
#include "colorsurf/io/pose.h"
#include "colorsurf/pipeline/pipeline.h"

#include <fmt/format.h>
#include <memory>

namespace colorsurf::cli
{

void add_merge(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "merge", "Merge scans into one, each keeping its scan lines (placed by --conf)");
    struct Options
    {
        std::vector<std::string> files;
        std::string conf;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("FILES", o->files, "Input scans or meshes, then the output file")
        ->required()
        ->expected(3, -1);
    cmd->add_option("--conf", o->conf,
                    "A Stanford .conf (\"bmesh NAME tx ty tz qx qy qz qw\" lines): each input "
                    "is moved by the entry of its file name first");
    cmd->footer("The channels every input has are kept (colors, normals, intensity, ...); a "
                "channel only some inputs have is dropped with a warning. Faces are kept when "
                "every input is a mesh. The first input's origin is the result's.");
    add_common_flags(*cmd, ctx, true);
    cmd->callback(
        [&ctx, o]
        {
            const std::string out = o->files.back();
            const std::vector<std::string> in(o->files.begin(), o->files.end() - 1);
            // Every output check before the first input is read.
            io::format_info(io::format_of(out));
            if (!ctx.in_place)
                for (const std::string& f : in)
                    io::check_not_same_file(f, out);
            // Each input's .conf entry, or an error naming the missing one, before any read.
            std::vector<Mat4d> poses;
            if (!o->conf.empty())
            {
                const io::MappedFile file(o->conf);
                for (const std::string& f : in)
                    poses.push_back(io::parse_pose(file.data(), o->conf, f));
            }
            const auto start = std::chrono::steady_clock::now();
            std::vector<ScanCloud> clouds;
            std::vector<std::vector<Face>> faces;
            nlohmann::json inputs = nlohmann::json::array();
            std::size_t input_points = 0, input_faces = 0;
            bool all_meshes = true;
            for (const std::string& f : in)
            {
                io::Geometry g = read_input(f, ctx);
                require_points(g, f);
                if (!poses.empty())
                    transform_cloud(g.points, poses[clouds.size()]);
                inputs.push_back({{"file", f},
                                  {"points", g.points.size()},
                                  {"lines", g.points.line_count()},
                                  {"faces", g.faces.size()}});
                input_points += g.points.size();
                input_faces += g.faces.size();
                all_meshes = all_meshes && !g.faces.empty();
                clouds.push_back(std::move(g.points));
                faces.push_back(std::move(g.faces));
            }
            MergeStats stats;
            ScanCloud merged = merge_clouds(clouds, &stats);
            std::vector<Face> merged_faces;
            if (all_meshes)
            {
                std::uint32_t base = 0;
                for (std::size_t k = 0; k < clouds.size(); ++k)
                {
                    for (const Face& f : faces[k])
                        merged_faces.push_back({f[0] + base, f[1] + base, f[2] + base});
                    base += static_cast<std::uint32_t>(clouds[k].size());
                }
            }
            else if (input_faces > 0)
                ctx.diagnostics.warn("merge: the faces are dropped, since not every input is a "
                                     "mesh");
            for (const std::string& c : stats.dropped_channels)
                ctx.diagnostics.warn("merge: " + c + " dropped: not every input has them");
            clouds.clear();
            const io::WriteSummary written =
                write_output(merged, merged_faces, out, in.front(), ctx);
            const double ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count();
            nlohmann::json j = counts(input_points, written.points, input_faces, written.faces, ms);
            j["inputs"] = inputs;
            j["lines"] = merged.line_count();
            j["dropped_channels"] = stats.dropped_channels;
            j["params"] = {{"conf", o->conf}};
            finish(ctx, j,
                   fmt::format("{} scans -> {}: {}, {}, {} ({:.0f} ms)\n", in.size(), out,
                               counted(written.points, "point"),
                               counted(merged.line_count(), "line"), counted(written.faces, "face"),
                               ms));
        });
}

} // namespace colorsurf::cli
