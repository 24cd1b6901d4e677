// SPDX-License-Identifier: MIT
// colorsurf register SRC DST OUT: moves the scan SRC onto the scan DST by ICP (align/icp.h) and
// writes the moved scan and the 4x4 matrix.
#include "../common.h"
#include "colorsurf/align/icp.h"
#include "colorsurf/core/transform.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/pose.h"
#include "colorsurf/pipeline/pipeline.h"
#include "colorsurf/pipeline/step.h"

#include <deque>
#include <fmt/format.h>
#include <memory>

namespace colorsurf::cli
{

namespace
{

/// The matrix's file when --matrix is not given: OUT's name with _matrix.txt for its extension
/// (never OUT itself, whatever OUT's extension).
std::filesystem::path default_matrix_path(const std::filesystem::path& out)
{
    std::filesystem::path p = out;
    p.replace_filename(out.stem().string() + "_matrix.txt");
    return p;
}

nlohmann::json rows_of(const Mat4d& m)
{
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 4; ++r)
        rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
    return rows;
}

} // namespace

void add_register(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "register", "Move the scan SRC onto the scan DST (ICP) and write it and the 4x4 matrix");
    struct Options
    {
        std::string src, dst, out, init, matrix;
        double min_overlap = 0.1;
        align::IcpParams params;
        std::vector<ParamField> fields;
        std::deque<std::string> choices;
    };
    auto o = std::make_shared<Options>();
    o->fields = param_fields(o->params);
    cmd->add_option("SRC", o->src, "The scan to move")->required();
    cmd->add_option("DST", o->dst, "The scan it is moved onto (stays where it is)")->required();
    cmd->add_option("OUT", o->out, "SRC moved onto DST, every channel and scan line kept")
        ->required();
    cmd->add_option("--init", o->init,
                    "Initial pose of SRC: a 4x4 matrix text file or a Stanford .conf / "
                    "'tx ty tz qx qy qz qw' line (default: as the files place them)");
    cmd->add_option("--matrix", o->matrix,
                    "Where the 4x4 matrix goes (default: OUT's name with _matrix.txt)");
    cmd->add_option("--min-overlap", o->min_overlap,
                    "Refuse (exit 2, nothing written) when less of SRC than this lies on DST")
        ->check(limits_check({.key = "min_overlap", .min = 0.0, .max = 1.0}))
        ->capture_default_str();
    add_param_flags(*cmd, o->fields, o->choices);
    cmd->footer(
        "The matrix maps SRC's world coordinates onto DST's (x_dst = M x_src, the initial pose "
        "included), written as 4 rows of 4 numbers; OUT and the matrix are written together or "
        "not at all. ICP runs coarse to fine (--levels), pairing each point with its nearest "
        "point of DST within a distance shrinking from --start-distance to --max-distance, "
        "point-to-plane with a robust kernel, so only the overlap pulls; --method colored adds "
        "the colors (for geometry that slides: a plane, a surface of revolution). rms: the "
        "inlier pairs' point-to-plane distances; overlap: the share of SRC with a point of DST "
        "within --max-distance. A run that ends by --max-iterations, not by --tolerance, is a "
        "warning (converged false, exit 0); an overlap under --min-overlap an error (exit 2).");
    add_common_flags(*cmd, ctx, true);
    cmd->callback(
        [&ctx, o]
        {
            const std::filesystem::path matrix_path =
                o->matrix.empty() ? default_matrix_path(o->out) : std::filesystem::path(o->matrix);
            io::format_of(o->out); // an unsupported output type fails before the work
            if (!ctx.in_place)
            {
                for (const std::string& input : {o->src, o->dst})
                    for (const std::filesystem::path& output :
                         {std::filesystem::path(o->out), matrix_path})
                        io::check_not_same_file(input, output);
            }
            const Mat4d initial =
                o->init.empty() ? Mat4d::Identity() : io::read_pose_of(o->init, o->src);
            io::Geometry src = read_input(o->src, ctx);
            const io::Geometry dst = read_input(o->dst, ctx);
            require_points(src, o->src);
            require_points(dst, o->dst);
            const ProgressBar bar(ctx);
            auto [r, ms] = pipeline::timed(
                [&] {
                    return align::register_icp(src.points, dst.points, initial, o->params,
                                               bar.get());
                });
            if (r.overlap < o->min_overlap)
                throw InvalidInput(fmt::format(
                    "{} and {} overlap too little: {:.1f} % of {} lies within {:.4g} of {} "
                    "(--min-overlap {:.3g}); nothing written. Give a nearer --init, or a larger "
                    "--start-distance",
                    o->src, o->dst, 100.0 * r.overlap, o->src, r.max_distance, o->dst,
                    o->min_overlap));
            if (!r.converged)
                ctx.diagnostics.warn(fmt::format(
                    "{}: ICP did not converge in {} iterations at the finest level (the last "
                    "step still moved more than --tolerance): check the result, or raise "
                    "--max-iterations",
                    o->src, o->params.max_iterations));
            transform_cloud(src.points, r.transform);
            {
                io::CommitGroup group;
                write_output(src.points, src.faces, o->out, o->src, ctx);
                io::AtomicWriter writer(matrix_path);
                io::write_pose(r.transform, writer);
                writer.commit();
                group.commit();
            }
            nlohmann::json j = counts(src.points.size(), src.points.size(), src.faces.size(),
                                      src.faces.size(), ms);
            align::IcpParams resolved = o->params;
            resolved.max_distance = r.max_distance;
            resolved.start_distance = r.start_distance;
            resolved.method = r.method;
            j["params"] = pipeline::params_to_json(pipeline::StepParams(resolved));
            j["target_points"] = dst.points.size();
            j["rms"] = r.rms;
            j["overlap"] = r.overlap;
            j["correspondences"] = r.correspondences;
            j["iterations"] = r.iterations;
            j["converged"] = r.converged;
            j["matrix"] = rows_of(r.transform);
            j["matrix_file"] = matrix_path.string();
            j["target_spacing"] = r.target_spacing;
            nlohmann::json levels = nlohmann::json::array();
            for (const align::IcpLevel& l : r.levels)
                levels.push_back({{"distance", l.distance},
                                  {"voxel", l.voxel},
                                  {"source_points", l.source_points},
                                  {"target_points", l.target_points},
                                  {"iterations", l.iterations},
                                  {"converged", l.converged},
                                  {"rms", l.rms},
                                  {"correspondences", l.correspondences}});
            j["levels"] = levels;
            finish(ctx, j,
                   fmt::format("register: {} onto {}: rms {:.4g}, overlap {:.1f} %, {} "
                               "iterations{} ({:.1f} ms) -> {}, {}\n",
                               o->src, o->dst, r.rms, 100.0 * r.overlap, r.iterations,
                               r.converged ? "" : " (not converged)", ms, o->out,
                               matrix_path.string()));
        });
}

} // namespace colorsurf::cli
