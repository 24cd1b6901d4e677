// SPDX-License-Identifier: MIT
// One geometry truth (issue 28): a job's state is one geometry, the points and the faces over
// them, so what a step's command writes and what a pipeline file's job writes are what
// run_step computed, for every registered step: the same points (world positions, colors),
// the same scan lines and the same faces. Before, a mesh step had to copy its vertices into
// the cloud by hand, and one that forgot wrote the old positions.
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/io/io.h"
#include "colorsurf/pipeline/pipeline.h"
#include "colorsurf/synth/synth.h"
#include "run_cli.h"
#include "support/test_util.h"

#include <algorithm>
#include <fstream>
#include <gtest/gtest.h>
#include <optional>
#include <string>

namespace colorsurf
{
namespace
{

// What a front starts a step from, as the CLI reads it: the file's points, its faces for a
// mesh step, the line breaks found for a step along lines.
pipeline::JobState state_of(const std::filesystem::path& file, const pipeline::Step& step)
{
    io::Geometry g = io::read(file);
    pipeline::JobState state;
    state.cloud = std::move(g.points);
    if (step.needs_mesh)
        state.faces = std::move(g.faces);
    if (step.needs_lines)
        ensure_line_breaks(state.cloud);
    return state;
}

// `written` holds what `state` says: every point at its place with its color, the scan lines,
// the faces. Empty when they agree, else what differs first.
std::string differs(const pipeline::JobState& state, const io::Geometry& written)
{
    const ScanCloud& a = state.cloud;
    const ScanCloud& b = written.points;
    if (a.size() != b.size())
        return std::to_string(b.size()) + " points written, " + std::to_string(a.size()) +
               " computed";
    const BBox box = bounding_box(a);
    const double tolerance = 1e-6 * std::max(1.0, box.diagonal());
    for (std::size_t i = 0; i < a.size(); ++i)
    {
        if ((a.world(i) - b.world(i)).norm() > tolerance)
            return "point " + std::to_string(i) + " written elsewhere than computed";
        if (a.has_colors() && (!b.has_colors() || a.colors[i] != b.colors[i]))
            return "point " + std::to_string(i) + " written with another color";
    }
    if (a.line_offsets != b.line_offsets)
        return std::to_string(b.line_count()) + " lines written, " +
               std::to_string(a.line_count()) + " computed";
    const std::vector<Face> none;
    if ((state.faces ? *state.faces : none) != written.faces)
        return std::to_string(written.faces.size()) + " faces written, " +
               std::to_string(state.face_count()) + " computed (or others)";
    return {};
}

class OneTruth : public ::testing::Test
{
protected:
    void SetUp() override
    {
        synth::SynthParams p;
        p.lines = 24;
        p.points_per_line = 80;
        p.noise = 0.05;
        p.spike_rate = 0.01;
        io::write_scan(synth::synthesize(p).cloud, scan_);
        const test::CliRun meshed =
            test::run_cli("mesh " + test::quoted(scan_) + " " + test::quoted(mesh_), dir_);
        ASSERT_EQ(meshed.exit_code, 0) << meshed.err;
    }

    test::TempDir dir_;
    std::filesystem::path scan_ = dir_ / "scan.ply";
    std::filesystem::path mesh_ = dir_ / "mesh.ply";
};

TEST_F(OneTruth, EveryStepsCommandWritesWhatTheStepComputed)
{
    for (const pipeline::Step& step : pipeline::steps())
    {
        if (step.keeps_points)
            continue; // fit writes its curves and surfaces: the next test
        if (step.key == "reconstruct")
            continue; // CGAL's surface differs between processes in a few faces (issue 31)
        const std::string key(step.key);
        const std::filesystem::path& in = step.needs_mesh ? mesh_ : scan_;
        const std::filesystem::path out = dir_ / (key + "_cli.ply");
        pipeline::JobState state = state_of(in, step);
        (void)pipeline::run_step(step, state, step.defaults());
        const test::CliRun run = test::run_cli(
            test::command_of(key) + " " + test::quoted(in) + " " + test::quoted(out), dir_);
        ASSERT_EQ(run.exit_code, 0) << key << ": " << run.err;
        EXPECT_EQ(differs(state, io::read(out)), "") << key;
    }
}

TEST_F(OneTruth, FitWritesTheSurfaceItFitted)
{
    const pipeline::Step& fit = *pipeline::find_step("fit");
    pipeline::JobState state = state_of(scan_, fit);
    (void)pipeline::run_step(fit, state, fit.defaults());
    ASSERT_TRUE(state.fitted);
    const std::filesystem::path out = dir_ / "fit.ply";
    const test::CliRun run =
        test::run_cli("fit " + test::quoted(scan_) + " " + test::quoted(out), dir_);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const pipeline::JobState sampled{
        to_scan_cloud(state.fitted->sampled), state.fitted->sampled.faces, {}};
    EXPECT_EQ(differs(sampled, io::read(out)), "");
}

// The same from a pipeline file: the step alone, after the mesh step for a mesh step, with the
// parameters a job gives it.
TEST_F(OneTruth, EveryStepInAPipelineFileWritesWhatTheStepComputed)
{
    for (const pipeline::Step& step : pipeline::steps())
    {
        if (step.keeps_points)
            continue; // the job writes fit's B-splines beside the mesh, as IGES
        if (step.key == "reconstruct")
            continue; // CGAL's surface differs between processes in a few faces (issue 31)
        const std::string key(step.key);
        auto job_params = [](const pipeline::Step& s)
        { return s.job_defaults ? s.job_defaults() : s.defaults(); };
        pipeline::JobState state;
        state.cloud = io::read(scan_).points;
        ensure_line_breaks(state.cloud); // the job finds them on the scan as read
        std::string list;
        if (step.needs_mesh)
        {
            const pipeline::Step& mesh = *pipeline::find_step("mesh");
            (void)pipeline::run_step(mesh, state, job_params(mesh));
            list = "{\"mesh\": {}}, ";
        }
        (void)pipeline::run_step(step, state, job_params(step));
        const std::filesystem::path file = dir_ / (key + ".json");
        std::ofstream(file) << "{\"steps\": [" << list << "{\"" << key << "\": {}}]}\n";
        const std::filesystem::path outdir = dir_ / ("job_" + key);
        const test::CliRun run =
            test::run_cli("process " + test::quoted(scan_) + " -o " + test::quoted(outdir) +
                              " --pipeline " + test::quoted(file) + " --formats ply",
                          dir_);
        ASSERT_EQ(run.exit_code, 0) << key << ": " << run.err;
        EXPECT_EQ(differs(state, io::read(outdir / "scan_processed.ply")), "") << key;
    }
}

} // namespace
} // namespace colorsurf
