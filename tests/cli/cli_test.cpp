// SPDX-License-Identifier: MIT
// The CLI contract of DESIGN.md: exit codes, --json keys, no partial or overwritten files.
#include "colorsurf/io/camera_json.h"
#include "colorsurf/io/io.h"
#include "run_cli.h"
#include "support/mesh_fixtures.h"
#include "support/test_util.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <set>
#include <sys/wait.h>
#include <tuple>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;

using RunResult = test::CliRun;

RunResult run(const std::string& args, const test::TempDir& dir)
{
    return test::run_cli(args, dir);
}

std::string q(const std::filesystem::path& p)
{
    return test::quoted(p);
}

TEST(Cli, ProcessRefusesAJobItCannotFinishBeforeWritingAnything)
{
    test::TempDir dir;
    // A line step chosen on an unorganized cloud (without the choice the job routes around it).
    test::write_file(dir / "cloud.xyz", "0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 0 1\n");
    test::write_file(dir / "job.json", "{\"despike\": true}");
    const RunResult r = run("process " + q(dir / "cloud.xyz") + " -o " + q(dir / "out") +
                                " --pipeline " + q(dir / "job.json"),
                            dir);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_THAT(r.err, HasSubstr("unorganized"));
    EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(Cli, ValuesOutOfRangeAreUsageErrorsNamedByTheirFlag)
{
    test::TempDir dir;
    ASSERT_EQ(
        run("synth " + q(dir / "s.ply") + " --lines 10 --points-per-line 20 -q", dir).exit_code, 0);
    const RunResult r =
        run("despike " + q(dir / "s.ply") + " " + q(dir / "o.ply") + " --max-run 9", dir);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("--max-run"));
    const RunResult w =
        run("smooth " + q(dir / "s.ply") + " " + q(dir / "o.ply") + " --window 4", dir);
    EXPECT_EQ(w.exit_code, 1);
    EXPECT_THAT(w.err, HasSubstr("--window"));
    for (const char* bad :
         {"simplify --method factor --n 1", "simplify --voxel -1", "outliers --k 0",
          "outliers --radius -2", "mesh --max-edge -1", "despike --max-angle 0"})
    {
        const std::string c(bad);
        const auto space = c.find(' ');
        const std::string flag = c.substr(c.rfind("--"), c.rfind(' ') - c.rfind("--"));
        const RunResult b = run(c.substr(0, space) + " " + q(dir / "s.ply") + " " +
                                    q(dir / "o.ply") + c.substr(space),
                                dir);
        EXPECT_EQ(b.exit_code, 1) << c << ": " << b.err;
        EXPECT_THAT(b.err, HasSubstr(flag)) << c;
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "o.ply"));
}

TEST(Cli, EmptyAndNonFiniteValuesAreUsageErrorsNamedByTheirFlag)
{
    test::TempDir dir;
    ASSERT_EQ(
        run("synth " + q(dir / "s.ply") + " --lines 10 --points-per-line 20 -q", dir).exit_code, 0);
    for (const char* bad :
         {"mesh --viewpoint nan,0,0", "delete --box 0,0,0,1,1,inf", "delete --lines ''",
          "delete --halfspace 0,0,0,0,0,-INF", "despike --max-angle NaN",
          "info --threads 2147483647", "info --threads -1"})
    {
        const std::string c(bad);
        const auto space = c.find(' ');
        const std::string cmd = c.substr(0, space);
        const std::string flag = c.substr(c.rfind("--"), c.rfind(' ') - c.rfind("--"));
        const std::string files =
            cmd == "info" ? q(dir / "s.ply") : q(dir / "s.ply") + " " + q(dir / "o.ply");
        const RunResult b = run(cmd + " " + files + c.substr(space), dir);
        EXPECT_EQ(b.exit_code, 1) << c << ": " << b.err;
        EXPECT_THAT(b.err, HasSubstr(flag)) << c;
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "o.ply"));
    // A file name that merely starts like a number is a file name.
    ASSERT_EQ(
        run("synth " + q(dir / "nan.ply") + " --lines 10 --points-per-line 20 -q", dir).exit_code,
        0);
}

TEST(Cli, AFileNameThatIsNotUtf8StillGivesJson)
{
    test::TempDir dir;
    const std::string name = "s\xff\xfe.ply"; // Latin-1 bytes, not UTF-8
    ASSERT_EQ(run("synth " + q(dir / name) + " --lines 10 --points-per-line 20 -q", dir).exit_code,
              0);
    const RunResult r = run("info " + q(dir / name) + " --json", dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["points"], 200);
    EXPECT_THAT(j["file"].get<std::string>(), HasSubstr("\xef\xbf\xbd")) << "U+FFFD";
}

// A step registered once in the pipeline (flip_normals) is a command with its flags from the
// step's fields, the standard --json keys and its parameters.
TEST(Cli, ARegisteredStepIsACommand)
{
    test::TempDir dir;
    ASSERT_EQ(
        run("synth " + q(dir / "s.ply") + " --object sphere --lines 20 --points-per-line 30 -q",
            dir)
            .exit_code,
        0);
    const RunResult m = run("mesh " + q(dir / "s.ply") + " " + q(dir / "m.ply") + " --json", dir);
    ASSERT_EQ(m.exit_code, 0) << m.err;
    const auto mj = nlohmann::json::parse(m.out);
    const RunResult f =
        run("flip-normals " + q(dir / "m.ply") + " " + q(dir / "f.ply") + " --json", dir);
    ASSERT_EQ(f.exit_code, 0) << f.err;
    const auto fj = nlohmann::json::parse(f.out);
    EXPECT_EQ(fj["input_faces"], mj["output_faces"]);
    EXPECT_EQ(fj["output_faces"], mj["output_faces"]);
    EXPECT_EQ(fj["params"]["normals"], true);
    const RunResult keep =
        run("flip-normals " + q(dir / "m.ply") + " " + q(dir / "k.ply") + " --keep-normals --json",
            dir);
    ASSERT_EQ(keep.exit_code, 0) << keep.err;
    EXPECT_EQ(nlohmann::json::parse(keep.out)["params"]["normals"], false);
    // A scan without faces is bad input for a mesh step.
    EXPECT_EQ(run("flip-normals " + q(dir / "s.ply") + " " + q(dir / "x.ply"), dir).exit_code, 2);
    EXPECT_FALSE(std::filesystem::exists(dir / "x.ply"));
    EXPECT_THAT(run("--help", dir).out, HasSubstr("flip-normals"));
}

TEST(Cli, CameraWritesAFittedCameraThatDeleteUses)
{
    test::TempDir dir;
    ASSERT_EQ(run("synth " + q(dir / "s.ply") +
                      " --mode translating --lines 30 "
                      "--points-per-line 40 -q",
                  dir)
                  .exit_code,
              0);
    const RunResult c =
        run("camera " + q(dir / "s.ply") + " " + q(dir / "cam.json") + " --size 400x300 -q", dir);
    ASSERT_EQ(c.exit_code, 0) << c.err;
    const auto cam = nlohmann::json::parse(test::read_file(dir / "cam.json"));
    EXPECT_EQ(cam["viewport"], nlohmann::json({0, 0, 400, 300}));
    // The whole window as the polygon: the fitted view sees every point, so all go.
    const RunResult d =
        run("delete " + q(dir / "s.ply") + " " + q(dir / "d.ply") +
                " --polygon '0,0 400,0 400,300 0,300' --camera " + q(dir / "cam.json") + " --json",
            dir);
    ASSERT_EQ(d.exit_code, 0) << d.err;
    EXPECT_EQ(nlohmann::json::parse(d.out)["output_points"], 0);
    EXPECT_EQ(
        run("camera " + q(dir / "s.ply") + " " + q(dir / "c2.json") + " --size 12", dir).exit_code,
        1);
}

// An XYZ file in no scan order (a scan written out and shuffled) is unorganized: the line
// commands refuse it as bad input and write nothing, info says so; a single profile (one ASC
// line in its own order) still smooths.
TEST(Cli, LineCommandsRefuseAnUnorganizedCloudAndInfoSaysSo)
{
    test::TempDir dir;
    ASSERT_EQ(
        run("synth " + q(dir / "s.xyz") + " --lines 30 --points-per-line 100 -q", dir).exit_code,
        0);
    std::vector<std::string> rows;
    {
        const std::string text = test::read_file(dir / "s.xyz");
        std::size_t at = 0;
        while (at < text.size())
        {
            const std::size_t end = text.find('\n', at);
            rows.push_back(text.substr(at, end - at + 1));
            at = end == std::string::npos ? text.size() : end + 1;
        }
    }
    ASSERT_GT(rows.size(), 1000u);
    std::string shuffled;
    for (std::size_t i = 0; i < rows.size(); ++i)
        shuffled += rows[(i * 7919) % rows.size()]; // a permutation: 7919 is prime
    test::write_file(dir / "u.xyz", shuffled);
    for (const char* command : {"smooth", "despike", "delete-broken-lines", "simplify"})
    {
        const RunResult r =
            run(std::string(command) + " " + q(dir / "u.xyz") + " " + q(dir / "o.ply"), dir);
        EXPECT_EQ(r.exit_code, 2) << command << ": " << r.err;
        EXPECT_THAT(r.err, HasSubstr("this cloud is unorganized")) << command;
        EXPECT_THAT(r.err, HasSubstr("format with scan lines")) << command;
        EXPECT_FALSE(std::filesystem::exists(dir / "o.ply")) << command;
    }
    EXPECT_EQ(
        run("simplify " + q(dir / "u.xyz") + " " + q(dir / "v.ply") + " --method voxel -q", dir)
            .exit_code,
        0);
    const RunResult info = run("info " + q(dir / "u.xyz"), dir);
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_THAT(info.out, HasSubstr("unorganized"));
    EXPECT_THAT(info.out, testing::Not(HasSubstr("scan line")));
    const auto j = nlohmann::json::parse(run("info " + q(dir / "u.xyz") + " --json", dir).out);
    EXPECT_EQ(j["unorganized"], true);
    EXPECT_EQ(j["lines"], 1);

    // One line of the scan in its own order: a profile.
    std::string profile;
    for (std::size_t i = 0; i < 100; ++i)
        profile += rows[i];
    test::write_file(dir / "p.asc", profile);
    const auto pj = nlohmann::json::parse(run("info " + q(dir / "p.asc") + " --json", dir).out);
    EXPECT_EQ(pj["unorganized"], false);
    const RunResult sm =
        run("smooth " + q(dir / "p.asc") + " " + q(dir / "p.ply") + " --json", dir);
    ASSERT_EQ(sm.exit_code, 0) << sm.err;
    EXPECT_EQ(nlohmann::json::parse(sm.out)["output_points"], 100);
}

// --view sensor sees a depth frame as its image: the window's top half holds the frame's top
// rows (OpenCV axes: y down), so a polygon drawn on the top half of the image deletes them.
TEST(Cli, CameraSensorViewSelectsWhatTheDepthImageShows)
{
    test::TempDir dir;
    ASSERT_EQ(
        run("synth " + q(dir / "d.ply") + " --mode depth --width 80 --height 60 -q", dir).exit_code,
        0);
    const RunResult c = run("camera " + q(dir / "d.ply") + " " + q(dir / "cam.json") +
                                " --view sensor --size 400x300 --json",
                            dir);
    ASSERT_EQ(c.exit_code, 0) << c.err;
    const auto cj = nlohmann::json::parse(c.out);
    EXPECT_EQ(cj["params"]["view"], "sensor");
    EXPECT_LT(cj["sensor"]["up"][1].get<double>(), -0.99) << "image y runs down";
    const RunResult d =
        run("delete " + q(dir / "d.ply") + " " + q(dir / "top.ply") +
                " --polygon '0,0 400,0 400,150 0,150' --camera " + q(dir / "cam.json") + " --json",
            dir);
    ASSERT_EQ(d.exit_code, 0) << d.err;
    EXPECT_GT(nlohmann::json::parse(d.out)["removed"].get<int>(), 0);
    const ScanCloud in = io::read(dir / "d.ply").points;
    const ScanCloud kept = io::read(dir / "top.ply").points;
    ASSERT_GT(kept.size(), in.size() / 4);
    ASSERT_LT(kept.size(), 3 * in.size() / 4);
    // What went is above what stayed in the image: smaller y / z (the row's ray).
    std::set<std::tuple<float, float, float>> stayed;
    double stayed_min = 1e9;
    for (std::size_t i = 0; i < kept.size(); ++i)
    {
        const Vec3d p = kept.world(i);
        stayed.insert({float(p.x()), float(p.y()), float(p.z())});
        stayed_min = std::min(stayed_min, p.y() / p.z());
    }
    double gone_max = -1e9;
    for (std::size_t i = 0; i < in.size(); ++i)
    {
        const Vec3d p = in.world(i);
        if (!stayed.count({float(p.x()), float(p.y()), float(p.z())}))
            gone_max = std::max(gone_max, p.y() / p.z());
    }
    EXPECT_LT(gone_max, stayed_min + 0.02);

    // No view from the sensor of a scan that is not in its scanner's frame.
    ASSERT_EQ(run("synth " + q(dir / "t.ply") +
                      " --mode translating --lines 20 "
                      "--points-per-line 30 -q",
                  dir)
                  .exit_code,
              0);
    const RunResult none =
        run("camera " + q(dir / "t.ply") + " " + q(dir / "c2.json") + " --view sensor", dir);
    EXPECT_EQ(none.exit_code, 2);
    EXPECT_THAT(none.err, HasSubstr("scanner's frame"));
    EXPECT_FALSE(std::filesystem::exists(dir / "c2.json"));
}

// front and top are one camera pitched by 90 degrees: both have world +x to the right; front
// has +z up on the screen, top (from +z) has +y up. On a depth frame (y down) the top view is
// seen from behind the frame and so shows its rows upside down: that is the view from +z, not a
// fault; --view sensor shows the image.
TEST(Cli, CameraFrontAndTopShareTheirRightAndPitchByAQuarterTurn)
{
    test::TempDir dir;
    ASSERT_EQ(run("synth " + q(dir / "t.ply") +
                      " --mode translating --lines 20 "
                      "--points-per-line 30 -q",
                  dir)
                  .exit_code,
              0);
    for (const char* view : {"front", "top"})
    {
        const auto cam_file = dir / (std::string(view) + ".json");
        ASSERT_EQ(run("camera " + q(dir / "t.ply") + " " + q(cam_file) + " --view " + view, dir)
                      .exit_code,
                  0);
        const Camera cam = io::read_camera(cam_file);
        const BBox box = bounding_box(io::read(dir / "t.ply").points);
        const Vec3d c = box.center();
        const double step = 0.1 * box.diagonal();
        const Vec3d at = cam.project(c);
        const Vec3d right = cam.project(c + Vec3d(step, 0, 0)) - at;
        const Vec3d up = cam.project(c + (std::string(view) == "front" ? Vec3d(0, 0, step)
                                                                       : Vec3d(0, step, 0))) -
                         at;
        EXPECT_GT(right.x(), 0.0) << view << ": +x to the right";
        EXPECT_NEAR(right.y(), 0.0, 1e-6 * std::abs(right.x())) << view;
        EXPECT_GT(up.y(), 0.0) << view << ": window y grows upwards (OpenGL)";
        EXPECT_NEAR(up.x(), 0.0, 1e-6 * std::abs(up.y())) << view;
    }
}

// A polygon that selects no point deletes nothing, and says so.
TEST(Cli, DeleteWarnsWhenThePolygonSelectsNothing)
{
    test::TempDir dir;
    ASSERT_EQ(run("synth " + q(dir / "s.ply") +
                      " --mode translating --lines 20 "
                      "--points-per-line 30 -q",
                  dir)
                  .exit_code,
              0);
    ASSERT_EQ(
        run("camera " + q(dir / "s.ply") + " " + q(dir / "cam.json") + " --size 400x300 -q", dir)
            .exit_code,
        0);
    // A corner of the window the fitted view leaves empty.
    const RunResult d =
        run("delete " + q(dir / "s.ply") + " " + q(dir / "d.ply") +
                " --polygon '0,0 5,0 5,5' --camera " + q(dir / "cam.json") + " --json",
            dir);
    ASSERT_EQ(d.exit_code, 0) << d.err;
    const auto j = nlohmann::json::parse(d.out);
    EXPECT_EQ(j["removed"], 0);
    EXPECT_EQ(j["selected"], 0);
    EXPECT_EQ(j["output_points"], j["input_points"]);
    EXPECT_EQ(j["warnings"], 1);
    EXPECT_THAT(d.err, HasSubstr("the polygon selects no point"));
    EXPECT_THAT(d.err, HasSubstr("nothing deleted"));
    // A polygon that selects points is no warning.
    const RunResult all =
        run("delete " + q(dir / "s.ply") + " " + q(dir / "e.ply") +
                " --polygon '0,0 400,0 400,300 0,300' --camera " + q(dir / "cam.json") + " --json",
            dir);
    ASSERT_EQ(all.exit_code, 0) << all.err;
    EXPECT_EQ(nlohmann::json::parse(all.out)["warnings"], 0);
    EXPECT_EQ(nlohmann::json::parse(all.out)["removed"], j["input_points"]);
}

// mesh --json says how the faces' side was chosen, and when that is a guess.
TEST(Cli, MeshReportsHowItOrientedTheFaces)
{
    test::TempDir dir;
    test::write_file(dir / "bowl.ply", test::bowl_range_grid_ply(12, 16));
    const RunResult g =
        run("mesh " + q(dir / "bowl.ply") + " " + q(dir / "g.ply") + " --json", dir);
    ASSERT_EQ(g.exit_code, 0) << g.err;
    const std::string guess =
        nlohmann::json::parse(g.out)["triangulation"]["orientation"].get<std::string>();
    EXPECT_EQ(guess.rfind("guess: ", 0), 0u) << guess;
    const RunResult v = run(
        "mesh " + q(dir / "bowl.ply") + " " + q(dir / "v.ply") + " --viewpoint 0,0,5 --json", dir);
    ASSERT_EQ(v.exit_code, 0) << v.err;
    EXPECT_EQ(nlohmann::json::parse(v.out)["triangulation"]["orientation"], "viewpoint");
}

TEST(Cli, SynthThenInfoJsonHasTheContractKeys)
{
    test::TempDir dir;
    const RunResult s = run("synth " + q(dir / "s.asc") +
                                " --object sphere --lines 20 "
                                "--points-per-line 50 --truth " +
                                q(dir / "t.json") + " -q",
                            dir);
    ASSERT_EQ(s.exit_code, 0) << s.err;
    const RunResult r = run("info " + q(dir / "s.asc") + " --json", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const char* key : {"points", "lines", "colors", "faces", "bbox", "input_points",
                            "output_points", "input_faces", "output_faces", "ms"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_GT(j["points"].get<int>(), 0);
    EXPECT_EQ(j["lines"], 20);
    EXPECT_EQ(j["colors"], true);
    const auto truth = nlohmann::json::parse(test::read_file(dir / "t.json"));
    EXPECT_EQ(truth["params"]["object"], "sphere");
}

TEST(Cli, EveryBadFileExitsTwoNamingFileAndLineAndWritesNothing)
{
    test::TempDir dir;
    std::size_t checked = 0;
    for (const auto& entry : std::filesystem::directory_iterator(test::data_dir() / "bad"))
    {
        const auto name = entry.path().filename().string();
        const auto out = dir / (name + ".out.ply");
        const RunResult r = run("convert " + q(entry.path()) + " " + q(out), dir);
        EXPECT_EQ(r.exit_code, 2) << name << ": " << r.err;
        EXPECT_THAT(r.err, HasSubstr("colorsurf: error: ")) << name;
        EXPECT_THAT(r.err, HasSubstr(name)) << name;
        EXPECT_FALSE(std::filesystem::exists(out)) << name;
        ++checked;
    }
    EXPECT_GE(checked, 20u);
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                            std::filesystem::directory_iterator()),
              1); // only stderr.txt: no partial outputs, no temporaries
}

TEST(Cli, NeverOverwritesTheInputUnlessInPlace)
{
    test::TempDir dir;
    ASSERT_EQ(
        run("synth " + q(dir / "a.ply") + " --lines 5 --points-per-line 10 -q", dir).exit_code, 0);
    const auto before = test::read_file(dir / "a.ply");
    const RunResult r =
        run("convert " + q(dir / "a.ply") + " " + q(dir / "a.ply") + " --encoding ascii", dir);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_THAT(r.err, HasSubstr("refusing to overwrite the input"));
    EXPECT_EQ(test::read_file(dir / "a.ply"), before);
    EXPECT_EQ(run("convert " + q(dir / "a.ply") + " " + q(dir / "a.ply") +
                      " --encoding ascii --in-place -q",
                  dir)
                  .exit_code,
              0);
    EXPECT_NE(test::read_file(dir / "a.ply"), before);
}

TEST(Cli, UsageErrorsExitOne)
{
    test::TempDir dir;
    EXPECT_EQ(run("", dir).exit_code, 1);
    EXPECT_EQ(run("frobnicate", dir).exit_code, 1);
    EXPECT_EQ(run("info", dir).exit_code, 1);
    EXPECT_EQ(run("synth x.asc --mode sideways", dir).exit_code, 1);
    EXPECT_EQ(run("--help", dir).exit_code, 0);
    EXPECT_EQ(run("process --help", dir).exit_code, 0);
    const RunResult v = run("--version", dir);
    EXPECT_EQ(v.exit_code, 0);
    EXPECT_THAT(v.out, HasSubstr("colorsurf "));
}

TEST(Cli, UnreadableAndUnsupportedFilesExitTwo)
{
    test::TempDir dir;
    EXPECT_EQ(run("info " + q(dir / "missing.asc"), dir).exit_code, 2);
    EXPECT_EQ(run("info " + q(dir / "x.e57"), dir).exit_code, 2);
    test::write_file(dir / "empty.asc", "");
    const RunResult e = run("convert " + q(dir / "empty.asc") + " " + q(dir / "e.ply"), dir);
    EXPECT_EQ(e.exit_code, 2);
    EXPECT_THAT(e.err, HasSubstr("holds no points"));
    EXPECT_EQ(run("info " + q(dir / "empty.asc") + " -q", dir).exit_code, 0);
}

// Every scan-line command runs on a synthetic scan, reports the contract keys and the resolved
// parameters, and writes a lighter (or, for smooth, equally large) cloud.
TEST(Cli, ScanLineCommandsReportCountsAndParameters)
{
    test::TempDir dir;
    ASSERT_EQ(
        run("synth " + q(dir / "s.ply") + " --spikes 0.01 --noise 0.02 --broken-lines 3 -q", dir)
            .exit_code,
        0);
    const std::vector<std::string> commands = {"despike",
                                               "smooth --filter median",
                                               "outliers --k 10",
                                               "outliers --radius 2",
                                               "simplify --method chord",
                                               "simplify --method factor --n 3",
                                               "simplify --method grid",
                                               "simplify --method voxel",
                                               "delete --min-line-points 6",
                                               "delete --components",
                                               "delete --box -1000,-1000,-1000,1000,1000,50"};
    for (const auto& c : commands)
    {
        const auto space = c.find(' ');
        const RunResult r =
            run(c.substr(0, space) + " " + q(dir / "s.ply") + " " + q(dir / "o.ply") +
                    (space == std::string::npos ? "" : c.substr(space)) + " --json",
                dir);
        ASSERT_EQ(r.exit_code, 0) << c << ": " << r.err;
        const auto j = nlohmann::json::parse(r.out);
        for (const char* key :
             {"input_points", "output_points", "input_faces", "output_faces", "ms", "params"})
            EXPECT_TRUE(j.contains(key)) << c << " lacks " << key;
        if (c.rfind("smooth", 0) == 0)
            EXPECT_EQ(j["output_points"], j["input_points"]) << c;
        else
            EXPECT_LT(j["output_points"].get<int>(), j["input_points"].get<int>()) << c;
    }
    // Two selections at once is a usage error.
    EXPECT_EQ(run("delete " + q(dir / "s.ply") + " " + q(dir / "o.ply") +
                      " --min-line-points 3 --components",
                  dir)
                  .exit_code,
              1);
}

TEST(Cli, ProcessWithoutInputRunsTheSampleAndWritesItsOutputs)
{
    test::TempDir dir;
    // The whole job: about a minute under the sanitizers on two busy cores, so more time than
    // the 120 s that catches a hang elsewhere.
    const RunResult r = test::run_cli("process -o " + q(dir / "out") + " --json", dir, 400);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_GT(j["output_points"].get<int>(), 1000);
    for (const char* f : {"sample.asc", "sample_processed.ply", "report.json", "sample_truth.json"})
        EXPECT_TRUE(std::filesystem::exists(dir / "out" / f)) << f;
    const auto report = nlohmann::json::parse(test::read_file(dir / "out" / "report.json"));
    EXPECT_EQ(report["steps"].size(), j["steps"].size());
    std::vector<std::string> names;
    for (const auto& step : report["steps"])
    {
        EXPECT_TRUE(step.contains("ms") && step.contains("output_points")) << step.dump();
        names.push_back(step["name"]);
    }
    // The chapter-6 scan-line stages ran, in order, and the job made the scan lighter.
    EXPECT_THAT(names, testing::IsSupersetOf({"synthesize", "delete broken lines", "despike",
                                              "mesh", "decimate", "write ply"}));
    EXPECT_LT(j["output_points"].get<int>(), report["steps"][0]["output_points"].get<int>());
    // The processed file is the mesh: its faces are the job's, and it is a clean manifold.
    EXPECT_GT(j["output_faces"].get<int>(), j["output_points"].get<int>());
    const RunResult info = run("info " + q(dir / "out" / "sample_processed.ply") + " --json", dir);
    ASSERT_EQ(info.exit_code, 0) << info.err;
    const auto m = nlohmann::json::parse(info.out);
    EXPECT_EQ(m["faces"], j["output_faces"]);
    EXPECT_TRUE(m["mesh"]["clean_manifold"].get<bool>()) << m["mesh"].dump();
    EXPECT_EQ(m["mesh"]["isolated_vertices"], 0);
}

TEST(Cli, ProcessFollowsAPipelineFile)
{
    test::TempDir dir;
    test::write_file(dir / "p.json", R"({"despike": false, "smooth": {"filter": "median"},
                                        "simplify": {"tolerance": 0.05}, "mesh": false})");
    const RunResult r =
        run("process -o " + q(dir / "out") + " --pipeline " + q(dir / "p.json") + " --json", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    std::vector<std::string> names;
    for (const auto& step : j["steps"])
    {
        names.push_back(step["name"]);
        if (step["name"] == "smooth")
        {
            EXPECT_EQ(step["params"]["filter"], "median");
        }
        if (step["name"] == "simplify chord")
        {
            EXPECT_DOUBLE_EQ(step["params"]["tolerance"].get<double>(), 0.05);
        }
    }
    EXPECT_THAT(names, testing::Not(testing::Contains("despike")));
    EXPECT_THAT(names, testing::Not(testing::Contains("mesh")));
    EXPECT_EQ(j["output_faces"], 0);
    EXPECT_EQ(j["pipeline"]["despike"], false);

    // A typo in a step or a parameter is bad input (exit 2) naming the file, and nothing runs.
    test::write_file(dir / "bad.json", R"({"smooth": {"windw": 5}})");
    const RunResult bad =
        run("process -o " + q(dir / "out2") + " --pipeline " + q(dir / "bad.json"), dir);
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_THAT(bad.err, HasSubstr("bad.json"));
    EXPECT_THAT(bad.err, HasSubstr("windw"));
    EXPECT_FALSE(std::filesystem::exists(dir / "out2" / "report.json"));
    test::write_file(dir / "broken.json", "{\n  \"mesh\": {\n    \"max_edge\": ,\n}");
    const RunResult broken =
        run("process -o " + q(dir / "out3") + " --pipeline " + q(dir / "broken.json"), dir);
    EXPECT_EQ(broken.exit_code, 2);
    EXPECT_THAT(broken.err, HasSubstr("broken.json:3"));
}

// A noisy sphere scan (s.ply) and its scan-line mesh (m.ply) in dir, for the mesh commands.
void noisy_sphere_mesh(const test::TempDir& dir)
{
    ASSERT_EQ(run("synth " + q(dir / "s.ply") +
                      " --object sphere --lines 40 --points-per-line 60 --noise 0.3 -q",
                  dir)
                  .exit_code,
              0);
    ASSERT_EQ(run("mesh " + q(dir / "s.ply") + " " + q(dir / "m.ply") + " -q", dir).exit_code, 0);
}

TEST(Cli, SmoothMeshSmoothsAMeshKeepsItsColorsAndReportsWhatItDid)
{
    test::TempDir dir;
    ASSERT_NO_FATAL_FAILURE(noisy_sphere_mesh(dir)); // s.ply, m.ply
    for (const std::string flags :
         {"", "--method laplace --weights cotan --lambda 0.3 --iterations 3",
          "--method desbrun --implicit --step 2", "--method taubin --lambda 0.6 --mu -0.7"})
    {
        const RunResult r = run("smooth-mesh " + q(dir / "m.ply") + " " + q(dir / "o.ply") + " " +
                                    flags + " --json",
                                dir);
        ASSERT_EQ(r.exit_code, 0) << flags << r.err;
        const auto j = nlohmann::json::parse(r.out);
        for (const char* key : {"input_points", "output_points", "input_faces", "output_faces",
                                "ms", "params", "volume_change", "rms_displacement"})
            EXPECT_TRUE(j.contains(key)) << flags << " " << key;
        EXPECT_EQ(j["input_faces"], j["output_faces"]);
        EXPECT_GT(j["rms_displacement"].get<double>(), 0.0) << flags;
        const auto in = nlohmann::json::parse(run("info " + q(dir / "m.ply") + " --json", dir).out);
        const auto out =
            nlohmann::json::parse(run("info " + q(dir / "o.ply") + " --json", dir).out);
        EXPECT_EQ(in["color_stats"], out["color_stats"]) << "colors stay with their vertices";
    }
    EXPECT_EQ(run("smooth-mesh " + q(dir / "m.ply") + " " + q(dir / "o.ply") + " --lambda 2", dir)
                  .exit_code,
              1);
    const RunResult points = run("smooth-mesh " + q(dir / "s.ply") + " " + q(dir / "o.ply"), dir);
    EXPECT_EQ(points.exit_code, 2);
    EXPECT_THAT(points.err, HasSubstr("works on a mesh"));
}

TEST(Cli, DecimateHalvesAMeshAndCompareMeasuresWhatItMoved)
{
    test::TempDir dir;
    ASSERT_NO_FATAL_FAILURE(noisy_sphere_mesh(dir)); // s.ply, m.ply
    // The figures are asked for (--quality): on a large mesh they cost about as much as the
    // decimation, and compare measures them anyway (issue 28).
    const RunResult plain =
        run("decimate " + q(dir / "m.ply") + " " + q(dir / "d.ply") + " --ratio 0.5 --json", dir);
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    EXPECT_FALSE(nlohmann::json::parse(plain.out).contains("hausdorff"));
    const RunResult r = run("decimate " + q(dir / "m.ply") + " " + q(dir / "d.ply") +
                                " --ratio 0.5 --quality --json",
                            dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const char* key : {"input_points", "output_points", "input_faces", "output_faces", "ms",
                            "params", "hausdorff", "mean_distance", "color_error"})
        EXPECT_TRUE(j.contains(key)) << key;
    const auto faces = j["input_faces"].get<std::size_t>();
    EXPECT_LE(j["output_faces"].get<std::size_t>(), (faces + 1) / 2 + 1);
    EXPECT_GT(j["output_faces"].get<std::size_t>(), faces / 2 - 2);
    EXPECT_GT(j["hausdorff"].get<double>(), 0.0);

    const RunResult c =
        run("compare " + q(dir / "m.ply") + " " + q(dir / "d.ply") + " --json", dir);
    ASSERT_EQ(c.exit_code, 0) << c.err;
    const auto k = nlohmann::json::parse(c.out);
    for (const char* key : {"hausdorff", "mean_distance", "color_error", "a_to_b", "b_to_a"})
        EXPECT_TRUE(k.contains(key)) << key;
    EXPECT_TRUE(k["color_error"].contains("mean") && k["color_error"].contains("p95"));
    EXPECT_NEAR(k["hausdorff"].get<double>(), j["hausdorff"].get<double>(),
                0.5 * j["hausdorff"].get<double>());
    const RunResult self =
        run("compare " + q(dir / "m.ply") + " " + q(dir / "m.ply") + " --json", dir);
    EXPECT_LT(nlohmann::json::parse(self.out)["hausdorff"].get<double>(), 1e-4);

    const RunResult none =
        run("decimate " + q(dir / "m.ply") + " " + q(dir / "d.ply") + " --ratio 0", dir);
    EXPECT_NE(none.exit_code, 0) << "no limit given";
    EXPECT_THAT(none.err, HasSubstr("faces, ratio or max_error"));
    EXPECT_EQ(run("decimate " + q(dir / "m.ply") + " " + q(dir / "d.ply") + " --ratio 1.5", dir)
                  .exit_code,
              1);
    EXPECT_EQ(run("compare " + q(dir / "m.ply") + " " + q(dir / "missing.ply"), dir).exit_code, 2);
}

// Issue 26: the target typed wins over the default ratio (0.5 came first and stopped the
// decimation at half, reporting the target reached), on the command and in a pipeline file.
TEST(Cli, DecimateFacesIsTheTargetTypedAndNotHalfTheMesh)
{
    test::TempDir dir;
    ASSERT_NO_FATAL_FAILURE(noisy_sphere_mesh(dir)); // s.ply, m.ply
    const RunResult r =
        run("decimate " + q(dir / "m.ply") + " " + q(dir / "d.ply") + " --faces 1000 --json", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_GT(j["input_faces"].get<std::size_t>(), 4000u);
    EXPECT_NEAR(j["output_faces"].get<double>(), 1000.0, 1.0);
    EXPECT_EQ(j["params"]["ratio"].get<double>(), 0.0);
    EXPECT_TRUE(j["reached_target"].get<bool>());
    // No target typed: the default halves it.
    const auto half = nlohmann::json::parse(
        run("decimate " + q(dir / "m.ply") + " " + q(dir / "h.ply") + " --json", dir).out);
    EXPECT_EQ(half["params"]["ratio"].get<double>(), 0.5);
    // A target typed as 0 is "none": the default stays.
    const RunResult zero =
        run("decimate " + q(dir / "m.ply") + " " + q(dir / "z.ply") + " --faces 0 --json", dir);
    ASSERT_EQ(zero.exit_code, 0) << zero.err;
    EXPECT_EQ(nlohmann::json::parse(zero.out)["params"]["ratio"].get<double>(), 0.5);
    EXPECT_NEAR(half["output_faces"].get<double>(), half["input_faces"].get<double>() / 2, 2.0);
    // process: --faces is the budget of the whole job, --formats its files.
    const RunResult p = run("process " + q(dir / "s.ply") + " -o " + q(dir / "out") +
                                " --faces 1500 --formats ply,glb,stl --json",
                            dir);
    ASSERT_EQ(p.exit_code, 0) << p.err;
    const auto pj = nlohmann::json::parse(p.out);
    EXPECT_NEAR(pj["output_faces"].get<double>(), 1500.0, 1.5);
    for (const char* f : {"s_processed.ply", "s_processed.glb", "s_processed.stl"})
        EXPECT_TRUE(std::filesystem::exists(dir / "out" / f)) << f;
    const auto info = nlohmann::json::parse(
        run("info " + q(dir / "out" / "s_processed.glb") + " --json", dir).out);
    EXPECT_EQ(info["faces"], pj["output_faces"]);
    const RunResult thesis =
        run("process " + q(dir / "s.ply") + " -o " + q(dir / "t") + " --chain thesis --json", dir);
    ASSERT_EQ(thesis.exit_code, 0) << thesis.err;
    const auto thesis_json = nlohmann::json::parse(thesis.out);
    std::vector<std::string> steps;
    for (const auto& st : thesis_json["steps"])
        steps.push_back(st["name"]);
    EXPECT_THAT(steps, testing::IsSupersetOf({"simplify chord", "smooth mesh"}));
    EXPECT_THAT(steps, testing::Not(testing::Contains("decimate")));
    EXPECT_EQ(run("process " + q(dir / "s.ply") + " -o " + q(dir / "o2") + " --formats xyz", dir)
                  .exit_code,
              1)
        << "a format without faces";
    EXPECT_EQ(
        run("process " + q(dir / "s.ply") + " -o " + q(dir / "o2") + " --faces 10 --ratio 0.1", dir)
            .exit_code,
        1);
}

// --lod: one file per level, each coarser, each compared with the input; a .glb holds them all.
TEST(Cli, DecimateLodWritesAChainOfLevelsAndOneGlbWithThemAsNodes)
{
    test::TempDir dir;
    ASSERT_NO_FATAL_FAILURE(noisy_sphere_mesh(dir)); // s.ply, m.ply
    const RunResult r = run("decimate " + q(dir / "m.ply") + " " + q(dir / "d.glb") +
                                " --lod 0.5,0.25,0.1 --quality --json",
                            dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_TRUE(j.contains("lod"));
    ASSERT_EQ(j["lod"].size(), 3u);
    const auto input_faces = j["input_faces"].get<std::size_t>();
    std::size_t previous = input_faces;
    double previous_error = 0.0;
    const double ratios[] = {0.5, 0.25, 0.1};
    for (std::size_t k = 0; k < 3; ++k)
    {
        const auto& level = j["lod"][k];
        const auto faces = level["output_faces"].get<std::size_t>();
        EXPECT_LT(faces, previous) << "level " << k + 1;
        EXPECT_NEAR(double(faces), ratios[k] * double(input_faces), 2.0) << "level " << k + 1;
        EXPECT_GE(level["hausdorff"].get<double>(), previous_error) << "level " << k + 1;
        previous = faces;
        previous_error = level["hausdorff"].get<double>();
        const auto file = dir / ("d_lod" + std::to_string(k + 1) + ".glb");
        ASSERT_TRUE(std::filesystem::exists(file)) << file;
        const RunResult info = run("info " + q(file) + " --json", dir);
        ASSERT_EQ(info.exit_code, 0) << info.err;
        EXPECT_EQ(nlohmann::json::parse(info.out)["faces"].get<std::size_t>(), faces);
    }
    // The one file: three meshes, one node each, the first listing the others (MSFT_lod);
    // read back, it is the finest level.
    const std::string glb = test::read_file(dir / "d.glb");
    ASSERT_GT(glb.size(), 20u);
    std::uint32_t json_length = 0;
    std::memcpy(&json_length, glb.data() + 12, 4);
    const auto doc = nlohmann::json::parse(glb.substr(20, json_length));
    EXPECT_EQ(doc["meshes"].size(), 3u);
    EXPECT_EQ(doc["nodes"].size(), 3u);
    EXPECT_EQ(doc["nodes"][0]["extensions"]["MSFT_lod"]["ids"], nlohmann::json::array({1, 2}));
    EXPECT_EQ(doc["scenes"][0]["nodes"], nlohmann::json::array({0}));
    const RunResult back = run("info " + q(dir / "d.glb") + " --json", dir);
    ASSERT_EQ(back.exit_code, 0) << back.err;
    EXPECT_EQ(nlohmann::json::parse(back.out)["faces"].get<std::size_t>(),
              j["lod"][0]["output_faces"].get<std::size_t>());

    // Levels must fall, and be fractions.
    for (const char* bad : {"0.5,0.6", "0.5,0", "1.5", "0.5 --ratio 0.3", "0.5 --faces 10"})
    {
        const RunResult e =
            run("decimate " + q(dir / "m.ply") + " " + q(dir / "e.ply") + " --lod " + bad, dir);
        EXPECT_EQ(e.exit_code, 1) << bad;
        EXPECT_THAT(e.err, HasSubstr("--lod")) << bad;
        EXPECT_FALSE(std::filesystem::exists(dir / "e_lod1.ply")) << bad;
    }
}

// fit: a surface over a scan to IGES (the B-spline) and to PLY (evaluated on its grid), curves
// of every line to DXF, one line's curve, the CPN table, and the errors users make.
TEST(Cli, FitWritesSurfacesAndCurvesAndTheirErrors)
{
    test::TempDir dir;
    ASSERT_EQ(run("synth " + q(dir / "s.ply") +
                      " --object sphere --lines 40 --points-per-line 120 --noise 0.05 -q",
                  dir)
                  .exit_code,
              0);
    const RunResult r = run("fit " + q(dir / "s.ply") + " " + q(dir / "f.igs") + " --json", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const char* key : {"input_points", "output_points", "ms", "params", "mean_error",
                            "max_error", "control_points", "surfaces", "curves", "grid"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["surfaces"], 1);
    EXPECT_EQ(j["params"]["target"], "surface");
    EXPECT_TRUE(j["closed"].get<bool>());          // a rotating scan closes round
    EXPECT_LT(j["mean_error"].get<double>(), 0.1); // noise 0.05 on a radius of 50
    const std::string igs = test::read_file(dir / "f.igs");
    EXPECT_NE(igs.find("     128"), std::string::npos) << "no rational B-spline surface entity";

    // The same surface evaluated: a mesh on the grid, near the scan everywhere.
    ASSERT_EQ(run("fit " + q(dir / "s.ply") + " " + q(dir / "f.ply") + " -q", dir).exit_code, 0);
    const TriMesh evaluated = io::read_mesh(dir / "f.ply");
    const auto grid = j["grid"].get<std::vector<std::size_t>>();
    EXPECT_EQ(evaluated.face_count(), 2 * (grid[0] - 1) * (grid[1] - 1));
    EXPECT_TRUE(evaluated.has_colors());
    // Every scan point near the surface (from the points to the mesh: the other way measures
    // the gaps between the scan's lines).
    const RunResult c =
        run("compare " + q(dir / "s.ply") + " " + q(dir / "f.ply") + " --json", dir);
    ASSERT_EQ(c.exit_code, 0) << c.err;
    const auto to_surface = nlohmann::json::parse(c.out)["a_to_b"];
    EXPECT_LT(to_surface["mean"].get<double>(), 0.06);
    EXPECT_LT(to_surface["max"].get<double>(), 0.3);

    // Curves of every line to DXF; one line's curve with a control count.
    const RunResult all =
        run("fit " + q(dir / "s.ply") + " " + q(dir / "l.dxf") + " --all-lines --json", dir);
    ASSERT_EQ(all.exit_code, 0) << all.err;
    EXPECT_EQ(nlohmann::json::parse(all.out)["curves"], 40);
    EXPECT_NE(test::read_file(dir / "l.dxf").find("SPLINE"), std::string::npos);
    const RunResult one = run("fit " + q(dir / "s.ply") + " " + q(dir / "c.igs") +
                                  " --curve 3 --control-count 10 --param centripetal --json",
                              dir);
    ASSERT_EQ(one.exit_code, 0) << one.err;
    const auto k = nlohmann::json::parse(one.out);
    EXPECT_EQ(k["control_points"], 10);
    EXPECT_EQ(k["curves"], 1);
    EXPECT_EQ(k["params"]["param"], "centripetal");

    // Thesis Table 4.1: the error at 10..90 % control points, falling overall.
    const RunResult table = run(
        "fit " + q(dir / "s.ply") + " " + q(dir / "t.igs") + " --all-lines --report --json", dir);
    ASSERT_EQ(table.exit_code, 0) << table.err;
    const auto rows = nlohmann::json::parse(table.out)["cpn_table"];
    ASSERT_EQ(rows.size(), 9u);
    EXPECT_LT(rows[8]["mean_error"].get<double>(), rows[0]["mean_error"].get<double>());
    EXPECT_LT(rows[0]["control_points"].get<int>(), rows[8]["control_points"].get<int>());

    // Mistakes: a line that is not there (bad input, 2), two targets or a CPN out of range
    // (usage, 1); nothing written.
    const RunResult missing =
        run("fit " + q(dir / "s.ply") + " " + q(dir / "x.igs") + " --curve 400", dir);
    EXPECT_EQ(missing.exit_code, 2);
    EXPECT_THAT(missing.err, HasSubstr("the scan has 40 lines"));
    EXPECT_EQ(
        run("fit " + q(dir / "s.ply") + " " + q(dir / "x.igs") + " --curve 1 --all-lines", dir)
            .exit_code,
        1);
    EXPECT_EQ(run("fit " + q(dir / "s.ply") + " " + q(dir / "x.igs") + " --control-points 0", dir)
                  .exit_code,
              1);
    EXPECT_FALSE(std::filesystem::exists(dir / "x.igs"));

    // B-spline smoothing of the scan's lines: a filter of smooth.
    const RunResult sm = run("smooth " + q(dir / "s.ply") + " " + q(dir / "sm.ply") +
                                 " --filter bspline --control-points 20 --json",
                             dir);
    ASSERT_EQ(sm.exit_code, 0) << sm.err;
    const auto m = nlohmann::json::parse(sm.out);
    EXPECT_EQ(m["params"]["filter"], "bspline");
    EXPECT_EQ(m["output_points"], m["input_points"]);
}

TEST(Cli, MeshTriangulatesAScanAndReportsItsDefects)
{
    test::TempDir dir;
    ASSERT_EQ(
        run("synth " + q(dir / "s.ply") + " --object sphere --lines 40 --points-per-line 60 -q",
            dir)
            .exit_code,
        0);
    const RunResult r =
        run("mesh " + q(dir / "s.ply") + " " + q(dir / "m.ply") + " --check --json", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const char* key : {"input_points", "output_points", "input_faces", "output_faces", "ms"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_GT(j["output_faces"].get<int>(), 0);
    EXPECT_TRUE(j["triangulation"]["closed"].get<bool>()); // a rotating scan
    EXPECT_TRUE(j["mesh"]["clean_manifold"].get<bool>());
    EXPECT_EQ(j["mesh"]["boundary_loops"], 2); // the rims at the poles
    const RunResult info = run("info " + q(dir / "m.ply") + " --json", dir);
    ASSERT_EQ(info.exit_code, 0) << info.err;
    const auto i = nlohmann::json::parse(info.out);
    EXPECT_EQ(i["faces"], j["output_faces"]);
    EXPECT_EQ(i["mesh"]["boundary_loops"], 2);
    EXPECT_TRUE(i["normals"].get<bool>());

    const RunResult open = run("mesh " + q(dir / "s.ply") + " " + q(dir / "o.ply") +
                                   " --open --max-edge 2.5 --normals none --json",
                               dir);
    ASSERT_EQ(open.exit_code, 0) << open.err;
    const auto o = nlohmann::json::parse(open.out);
    EXPECT_FALSE(o["triangulation"]["closed"].get<bool>());
    EXPECT_DOUBLE_EQ(o["triangulation"]["max_edge_along"].get<double>(), 2.5);
    EXPECT_LT(o["output_faces"].get<int>(), j["output_faces"].get<int>());

    // An unorganized cloud has no lines to stitch: bad input, nothing written.
    test::write_file(dir / "flat.xyz", "0 0 0\n1 0 0\n0 1 0\n");
    const RunResult flat = run("mesh " + q(dir / "flat.xyz") + " " + q(dir / "f.ply"), dir);
    EXPECT_EQ(flat.exit_code, 2);
    EXPECT_THAT(flat.err, HasSubstr("scan lines"));
    EXPECT_FALSE(std::filesystem::exists(dir / "f.ply"));
    EXPECT_EQ(run("mesh " + q(dir / "s.ply") + " " + q(dir / "x.ply") + " --open --closed", dir)
                  .exit_code,
              1);
}

} // namespace
} // namespace colorsurf
