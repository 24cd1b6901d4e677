// SPDX-License-Identifier: MIT
// --removed (issue 31): every command of a step that deletes points, and `colorsurf delete`,
// writes the deleted points beside OUT, both or neither; OUT and REMOVED add up to IN exactly.
#include "colorsurf/io/io.h"
#include "colorsurf/pipeline/step.h"
#include "colorsurf/synth/depth_frame.h"
#include "run_cli.h"
#include "support/test_util.h"

#include <algorithm>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

namespace colorsurf::removed_cli_test
{
namespace
{

using Point = std::tuple<float, float, float, int, int, int>;

// The points of a file as position and color, sorted: a multiset to compare.
std::vector<Point> points_of(const std::filesystem::path& path)
{
    const ScanCloud c = io::read(path).points;
    std::vector<Point> out;
    for (std::size_t i = 0; i < c.size(); ++i)
    {
        const Rgb8 rgb = c.has_colors() ? c.colors[i] : Rgb8{0, 0, 0};
        out.emplace_back(c.positions[i].x(), c.positions[i].y(), c.positions[i].z(), rgb.r, rgb.g,
                         rgb.b);
    }
    std::sort(out.begin(), out.end());
    return out;
}

// A small depth frame (a floor, a table, walls) with spikes, and five stray lines of three
// points each floating in front of it: something for every deleting step to delete.
ScanCloud dirty_frame()
{
    ScanCloud c =
        synth::synthesize_depth_frame({.width = 160, .height = 120, .spike_rate = 0.01}).cloud;
    for (int k = 0; k < 5; ++k)
    {
        for (int j = 0; j < 3; ++j)
        {
            c.positions.emplace_back(-0.3f + 0.15f * float(k) + 0.004f * float(j), -0.2f, 0.6f);
            if (c.has_colors())
                c.colors.push_back({255, 0, 255});
            if (c.has_sample_index())
                c.sample_index.push_back(std::uint32_t(j));
        }
        c.end_line();
    }
    return c;
}

// The flags that make each deleting command delete something of the scan below.
std::string flags_for(std::string_view key)
{
    if (key == "delete_region")
        return "--box -10,0.5,0,10,10,10";
    return "";
}

class Removed : public ::testing::Test
{
protected:
    void SetUp() override
    {
        in = dir / "in.ply";
        io::write_scan(dirty_frame(), in);
    }

    // Runs COMMAND IN OUT FLAGS --removed R and checks that OUT and R add up to IN.
    void check(const std::string& command, const std::string& flags)
    {
        const auto out = dir / (command + "_out.ply");
        const auto removed = dir / (command + "_removed.ply");
        const test::CliRun r =
            test::run_cli(command + " " + test::quoted(in) + " " + test::quoted(out) + " " + flags +
                              " --removed " + test::quoted(removed) + " --json",
                          dir);
        ASSERT_EQ(r.exit_code, 0) << command << ": " << r.err;
        const nlohmann::json j = nlohmann::json::parse(r.out);
        const std::vector<Point> all = points_of(in);
        const std::vector<Point> kept = points_of(out);
        const std::vector<Point> gone = points_of(removed);
        EXPECT_GT(gone.size(), 0u) << command << " deleted nothing";
        EXPECT_EQ(kept.size() + gone.size(), all.size()) << command;
        EXPECT_EQ(j["input_points"], all.size()) << command;
        EXPECT_EQ(j["output_points"], kept.size()) << command;
        EXPECT_EQ(j["removed_file"]["points"], gone.size()) << command;
        // The removed file's points are exactly those missing from OUT.
        std::vector<Point> missing;
        std::set_difference(all.begin(), all.end(), kept.begin(), kept.end(),
                            std::back_inserter(missing));
        EXPECT_EQ(missing, gone) << command;
        // The removed points keep their scan lines: none has more lines than the input.
        const ScanCloud g = io::read(removed).points;
        EXPECT_GE(g.line_count(), 1u);
        EXPECT_LE(g.line_count(), io::read(in).points.line_count()) << command;
    }

    test::TempDir dir;
    std::filesystem::path in;
};

TEST_F(Removed, EveryDeletingStepsCommandWritesWhatItDeleted)
{
    std::size_t deleting = 0;
    for (const pipeline::Step& step : pipeline::steps())
    {
        const std::string command = test::command_of(step.key);
        const test::CliRun help = test::run_cli(command + " --help", dir);
        EXPECT_EQ(help.out.find("--removed") != std::string::npos, step.deletes) << command;
        if (!step.deletes)
            continue;
        ++deleting;
        check(command, flags_for(step.key));
    }
    EXPECT_GE(deleting, 5u);
}

TEST_F(Removed, TheDeleteCommandToo)
{
    check("delete", "--box -10,0.5,0,10,10,10");
    check("delete", "--min-line-points 4");
}

TEST_F(Removed, BothFilesOrNeither)
{
    const auto out = dir / "out.ply";
    // A removed file that cannot be written: OUT is not written either.
    const test::CliRun r =
        test::run_cli("planes " + test::quoted(in) + " " + test::quoted(out) + " --removed " +
                          test::quoted(dir / "no" / "such" / "dir" / "r.ply"),
                      dir);
    EXPECT_NE(r.exit_code, 0);
    EXPECT_FALSE(std::filesystem::exists(out)) << "OUT landed without REMOVED";
    // REMOVED naming OUT, or an unknown type, fails before any work.
    const test::CliRun same = test::run_cli(
        "despike " + test::quoted(in) + " " + test::quoted(out) + " --removed " + test::quoted(out),
        dir);
    EXPECT_EQ(same.exit_code, 1) << same.err;
    EXPECT_FALSE(std::filesystem::exists(out));
    const test::CliRun type =
        test::run_cli("despike " + test::quoted(in) + " " + test::quoted(out) + " --removed " +
                          test::quoted(dir / "r.unknown"),
                      dir);
    EXPECT_NE(type.exit_code, 0);
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(Removed, PlanesReportsEachPlane)
{
    const auto out = dir / "out.ply";
    const test::CliRun r = test::run_cli(
        "planes " + test::quoted(in) + " " + test::quoted(out) + " --axis 0,-1,0 --json", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["shapes"].size(), 1u) << j.dump();
    // Facing up, the table top y = 0.35 is the largest plane (the floor, seen at a grazing
    // angle, has a quarter of its points), facing the camera (y down).
    std::size_t on = 0;
    for (const nlohmann::json& plane : j["shapes"])
    {
        EXPECT_NEAR(plane["normal"][1].get<double>(), -1.0, 1e-3);
        EXPECT_GT(plane["rms"].get<double>(), 0.0);
        on += plane["inliers"].get<std::size_t>();
    }
    EXPECT_NEAR(j["shapes"][0]["d"].get<double>(), 0.35, 0.01);
    EXPECT_EQ(on, j["input_points"].get<std::size_t>() - j["output_points"].get<std::size_t>());
    // --keep-shapes keeps exactly those.
    const test::CliRun k = test::run_cli("planes " + test::quoted(in) + " " + test::quoted(out) +
                                             " --axis 0,-1,0 --keep-shapes --json",
                                         dir);
    ASSERT_EQ(k.exit_code, 0) << k.err;
    EXPECT_EQ(nlohmann::json::parse(k.out)["output_points"], on);
}

} // namespace
} // namespace colorsurf::removed_cli_test
