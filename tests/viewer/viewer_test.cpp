// SPDX-License-Identifier: MIT
// colorsurf-view and colorsurf render as a user runs them: scripts replay UI actions and must
// give exactly what the CLI gives; screenshots must open in a real image reader; the window
// (GLFW + Dear ImGui under Xvfb) runs the same scripts as the offscreen context.
#include "cli/run_cli.h"
#include "colorsurf/core/camera.h"
#include "colorsurf/io/image.h"
#include "colorsurf/io/io.h"
#include "colorsurf/pipeline/pipeline.h"
#include "support/test_util.h"

#include <cmath>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace colorsurf::test
{
namespace
{

using colorsurf::Camera;
using ::testing::HasSubstr;

CliRun view(const std::string& args, const TempDir& dir, int timeout = 300)
{
    return run_program(COLORSURF_VIEW, args, dir, timeout);
}

CliRun cli(const std::string& args, const TempDir& dir)
{
    return run_cli(args, dir, 300);
}

// Runs a script offscreen (or in a hidden window under Xvfb with `window`).
CliRun script(const TempDir& dir, const std::string& text, bool window = false)
{
    write_file(dir / "s.txt", text);
    const std::string args = "--script " + quoted(dir / "s.txt");
    if (!window)
        return view("--offscreen " + args, dir);
    return run_program("xvfb-run -a -s '-screen 0 1600x1200x24' " + std::string(COLORSURF_VIEW),
                       args, dir, 300);
}

bool have_xvfb()
{
    return std::system("command -v xvfb-run >/dev/null 2>&1") == 0;
}

std::vector<nlohmann::json> statuses(const std::string& out)
{
    std::vector<nlohmann::json> s;
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line))
        if (!line.empty() && line[0] == '{')
            s.push_back(nlohmann::json::parse(line));
    return s;
}

// Equal file contents, told without printing them (they are binary and large).
::testing::AssertionResult same_bytes(const std::filesystem::path& a,
                                      const std::filesystem::path& b)
{
    const std::string x = read_file(a), y = read_file(b);
    if (x == y)
        return ::testing::AssertionSuccess();
    std::size_t at = 0;
    while (at < x.size() && at < y.size() && x[at] == y[at])
        ++at;
    return ::testing::AssertionFailure()
           << a.filename() << " (" << x.size() << " bytes) and " << b.filename() << " (" << y.size()
           << " bytes) differ from byte " << at;
}

std::size_t not_background(const Image& image)
{
    std::size_t n = 0;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            n += !(image.at(x, y) == Rgb8{255, 255, 255});
    return n;
}

// A depth frame and a camera of it, as a user would make them.
struct Frame
{
    TempDir dir;
    std::filesystem::path scan = dir / "frame.ply";
    std::filesystem::path camera = dir / "cam.json";
    Frame()
    {
        EXPECT_EQ(cli("synth " + quoted(scan) + " --mode depth --width 320 --height 240 -q", dir)
                      .exit_code,
                  0);
        EXPECT_EQ(cli("camera " + quoted(scan) + " " + quoted(camera) +
                          " --view sensor --size 640x480 -q",
                      dir)
                      .exit_code,
                  0);
    }
};

// A concave lasso over the frame (mouse pixels of the 640x480 camera).
const std::string kLasso = "60,60 400,40 420,300 250,180 90,400";

TEST(Viewer, AScriptedLassoDeletesExactlyWhatTheCliDeletes)
{
    const Frame f;
    for (const bool visible_only : {false, true})
    {
        const std::string flag = visible_only ? " --visible-only" : "";
        ASSERT_EQ(cli("delete " + quoted(f.scan) + " " + quoted(f.dir / "cli.ply") +
                          " --polygon '" + kLasso + "' --camera " + quoted(f.camera) + flag + " -q",
                      f.dir)
                      .exit_code,
                  0);
        const CliRun r =
            script(f.dir, "open " + f.scan.string() + "\ncamera " + f.camera.string() +
                              "\nselect visible-only " + (visible_only ? "on" : "off") +
                              "\nselect lasso " + kLasso + "\nstatus\ndelete\nexport " +
                              (f.dir / "view.ply").string() + "\n");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto s = statuses(r.out);
        ASSERT_EQ(s.size(), 1u);
        EXPECT_GT(s[0]["selected"].get<std::size_t>(), 1000u) << "the lasso selects something";
        EXPECT_TRUE(same_bytes(f.dir / "view.ply", f.dir / "cli.ply"))
            << "visible_only " << visible_only;
    }
}

TEST(Viewer, VisibleOnlyKeepsTheHiddenSideOfASphereAndRemovesTheVisibleOne)
{
    // Dense enough that its points cover the view without gaps (about 1.3 pixels apart): a
    // back point seen through a hole between front points is visible, by the depth buffer's rule.
    const TempDir dir;
    ASSERT_EQ(cli("synth " + quoted(dir / "sphere.ply") +
                      " --object sphere --mode rotating --lines 720 --points-per-line 600 -q",
                  dir)
                  .exit_code,
              0);
    ASSERT_EQ(cli("camera " + quoted(dir / "sphere.ply") + " " + quoted(dir / "top.json") +
                      " --view top --size 500x500 -q",
                  dir)
                  .exit_code,
              0);
    const CliRun r = script(dir, "open " + (dir / "sphere.ply").string() + "\ncamera " +
                                     (dir / "top.json").string() +
                                     "\nselect visible-only on\nselect polygon 0,0 500,0 "
                                     "500,500 0,500\ndelete\nexport " +
                                     (dir / "kept.ply").string() + "\n");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const ScanCloud before = io::read_scan(dir / "sphere.ply");
    const ScanCloud kept = io::read_scan(dir / "kept.ply");
    const Camera cam =
        fit_camera(bounding_box(before), 500, 500, 45.0, Vec3d(0, 0, -1), Vec3d(0, 1, 0));
    const Vec3d eye = cam.view.inverse().col(3).head<3>();
    const Vec3d centre(0, 0, 50);
    const auto facing = [&](const Vec3d& p)
    { return (p - centre).normalized().dot((eye - p).normalized()); };
    std::size_t hidden = 0;
    for (std::size_t i = 0; i < before.size(); ++i)
        hidden += facing(before.world(i)) < -0.05;
    std::size_t visible_left = 0;
    for (std::size_t i = 0; i < kept.size(); ++i)
        visible_left += facing(kept.world(i)) > 0.05;
    EXPECT_EQ(visible_left, 0u) << "every visible point of the region is removed";
    EXPECT_GE(kept.size(), hidden) << "the hidden side stays";
    EXPECT_LE(kept.size(), hidden + before.size() / 20);
}

TEST(Viewer, UndoRestoresTheCountAndTheBytesAndRedoIsTheCliChain)
{
    const Frame f;
    const std::string s = "open " + f.scan.string() + "\ncamera " + f.camera.string() +
                          "\nexport " + (f.dir / "a.ply").string() + "\nselect polygon " + kLasso +
                          "\ndelete\nstep despike\nstatus\nundo\nundo\nstatus\nexport " +
                          (f.dir / "b.ply").string() + "\nredo\nredo\nstatus\nexport " +
                          (f.dir / "c.ply").string() + "\n";
    const CliRun r = script(f.dir, s);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto st = statuses(r.out);
    ASSERT_EQ(st.size(), 3u);
    const ScanCloud input = io::read_scan(f.scan);
    EXPECT_LT(st[0]["points"].get<std::size_t>(), input.size());
    EXPECT_EQ(st[1]["points"].get<std::size_t>(), input.size());
    EXPECT_EQ(st[1]["undo"], "");
    EXPECT_EQ(st[2]["points"], st[0]["points"]);
    EXPECT_TRUE(same_bytes(f.dir / "a.ply", f.dir / "b.ply")) << "undo restores the bytes";
    ASSERT_EQ(cli("delete " + quoted(f.scan) + " " + quoted(f.dir / "d.ply") + " --polygon '" +
                      kLasso + "' --camera " + quoted(f.camera) + " -q",
                  f.dir)
                  .exit_code,
              0);
    ASSERT_EQ(
        cli("despike " + quoted(f.dir / "d.ply") + " " + quoted(f.dir / "e.ply") + " -q", f.dir)
            .exit_code,
        0);
    EXPECT_TRUE(same_bytes(f.dir / "c.ply", f.dir / "e.ply"));
}

TEST(Viewer, EveryStepsPanelGivesTheCliCommandsOutput)
{
    const TempDir dir;
    const auto scan = dir / "scan.ply";
    const auto mesh = dir / "mesh.ply";
    ASSERT_EQ(cli("synth " + quoted(scan) +
                      " --lines 60 --points-per-line 80 --noise 0.2 "
                      "--spikes 0.01 -q",
                  dir)
                  .exit_code,
              0);
    ASSERT_EQ(cli("mesh " + quoted(scan) + " " + quoted(mesh) + " -q", dir).exit_code, 0);
    std::size_t compared = 0;
    for (const pipeline::Step& step : pipeline::steps())
    {
        const auto in = step.needs_mesh ? mesh : scan;
        // PLY for every step (fit: its surface as evaluated; an IGES file holds its name and
        // the time it was written).
        const std::string ext = ".ply";
        const auto out_cli = dir / (std::string(step.key) + "_cli" + ext);
        const auto out_view = dir / (std::string(step.key) + "_view" + ext);
        const CliRun c =
            cli(command_of(step.key) + " " + quoted(in) + " " + quoted(out_cli) + " -q", dir);
        const CliRun v = script(dir, "open " + in.string() + "\nstep " + std::string(step.key) +
                                         "\nexport " + out_view.string() + "\n");
        EXPECT_EQ(v.exit_code == 0, c.exit_code == 0)
            << step.key << ": cli " << c.err << " / viewer " << v.err;
        if (c.exit_code != 0 || v.exit_code != 0)
            continue;
        ++compared;
        EXPECT_TRUE(same_bytes(out_view, out_cli)) << step.key;
    }
    EXPECT_GE(compared, pipeline::steps().size() - 1);
}

TEST(Viewer, ACancelledStepLeavesTheScanAsItWas)
{
    const TempDir dir;
    ASSERT_EQ(
        cli("synth " + quoted(dir / "big.ply") + " --lines 400 --points-per-line 1000 -q", dir)
            .exit_code,
        0);
    const CliRun r = script(
        dir, "open " + (dir / "big.ply").string() + "\nexport " + (dir / "a.ply").string() +
                 "\nstart mesh\ncancel\nwait\nstatus\nexport " + (dir / "b.ply").string() + "\n");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto st = statuses(r.out);
    ASSERT_EQ(st.size(), 1u);
    EXPECT_THAT(st[0]["message"].get<std::string>(), HasSubstr("cancelled"));
    EXPECT_EQ(st[0]["faces"], 0);
    EXPECT_EQ(st[0]["undo"], "") << "nothing to undo: the step left nothing";
    EXPECT_TRUE(same_bytes(dir / "a.ply", dir / "b.ply"));
}

TEST(Viewer, APreviewMarksWhatTheStepRemovesAndChangesNothing)
{
    const TempDir dir;
    const auto scan = dir / "scan.ply";
    ASSERT_EQ(
        cli("synth " + quoted(scan) + " --lines 80 --points-per-line 100 --spikes 0.02 -q", dir)
            .exit_code,
        0);
    ASSERT_EQ(cli("despike " + quoted(scan) + " " + quoted(dir / "d.ply") + " -q", dir).exit_code,
              0);
    const std::size_t removed = io::read_scan(scan).size() - io::read_scan(dir / "d.ply").size();
    ASSERT_GT(removed, 0u);
    const CliRun r = script(dir, "open " + scan.string() + "\npreview despike\nstatus\nexport " +
                                     (dir / "same.ply").string() + "\npreview smooth\nstatus\n");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto st = statuses(r.out);
    ASSERT_EQ(st.size(), 2u);
    EXPECT_EQ(st[0]["previewed"], removed) << "the points despike removes, marked";
    EXPECT_EQ(st[0]["points"], io::read_scan(scan).size()) << "and none removed";
    EXPECT_EQ(st[0]["undo"], "");
    EXPECT_EQ(st[1]["previewed"], 0) << "smooth moves points: nothing to mark";
    EXPECT_THAT(st[1]["message"].get<std::string>(), HasSubstr("moves points"));
}

TEST(Viewer, ASavedPolygonAndCameraDeleteTheSamePointsFromTheCli)
{
    const Frame f;
    const CliRun r = script(f.dir, "open " + f.scan.string() + "\ncamera " + f.camera.string() +
                                       "\nrotate 40 -25\nselect visible-only on\nselect lasso " +
                                       kLasso + "\nsave-polygon " + (f.dir / "poly.txt").string() +
                                       " " + (f.dir / "view.json").string() + "\ndelete\nexport " +
                                       (f.dir / "view.ply").string() + "\n");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::string polygon = read_file(f.dir / "poly.txt");
    while (!polygon.empty() && polygon.back() == '\n')
        polygon.pop_back();
    ASSERT_EQ(cli("delete " + quoted(f.scan) + " " + quoted(f.dir / "cli.ply") + " --polygon '" +
                      polygon + "' --camera " + quoted(f.dir / "view.json") + " --visible-only -q",
                  f.dir)
                  .exit_code,
              0);
    EXPECT_TRUE(same_bytes(f.dir / "view.ply", f.dir / "cli.ply"));
}

TEST(Viewer, AStepWhoseScanChangedMeanwhileLeavesNoResultAndKeepWithoutSelectionKeepsAll)
{
    const Frame f;
    const CliRun r = script(f.dir, "open " + f.scan.string() + "\nstart mesh\nopen " +
                                       f.scan.string() + "\nwait\nstatus\nkeep\nstatus\n");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto st = statuses(r.out);
    ASSERT_EQ(st.size(), 2u);
    // The mesh ran on the scan opened first; the second open replaced it meanwhile.
    EXPECT_EQ(st[0]["faces"], 0);
    EXPECT_THAT(st[0]["message"].get<std::string>(), HasSubstr("changed while the step ran"));
    EXPECT_EQ(st[1]["points"], io::read_scan(f.scan).size()) << "keep with nothing selected";
    EXPECT_EQ(st[1]["undo"], "");
}

TEST(Viewer, ScreenshotsInEachFormatOpenInARealImageReader)
{
    const Frame f;
    for (const char* name : {"shot.png", "shot.jpg", "shot.bmp"})
    {
        const auto out = f.dir / name;
        const CliRun r = view(
            quoted(f.scan) + " --offscreen --screenshot " + quoted(out) + " --size 320x200", f.dir);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        // Python's PIL (Debian python3-pil) is an independent decoder.
        const CliRun pil =
            run_program("/usr/bin/python3",
                        "-c \"import sys; from PIL import Image; im = Image.open(sys.argv[1]); "
                        "im.load(); print(im.format, im.size[0], im.size[1])\" " +
                            quoted(out),
                        f.dir);
        ASSERT_EQ(pil.exit_code, 0) << pil.err;
        EXPECT_THAT(pil.out, HasSubstr("320 200"));
        const Image image = io::read_image(out);
        EXPECT_GT(not_background(image), 320u * 200u / 4) << name << " is not blank";
    }
}

TEST(Viewer, ScriptErrorsNameTheLineAndLeaveNoOutput)
{
    const Frame f;
    const CliRun r = script(f.dir, "open " + f.scan.string() + "\n\nfrobnicate\nexport " +
                                       (f.dir / "never.ply").string() + "\n");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_THAT(r.err, HasSubstr("s.txt:3:"));
    EXPECT_FALSE(std::filesystem::exists(f.dir / "never.ply"));
    const CliRun bad = script(f.dir, "open " + f.scan.string() + "\nstep decimate ratio=7\n");
    EXPECT_NE(bad.exit_code, 0);
    EXPECT_THAT(bad.err, HasSubstr("decimate.ratio"));
    const CliRun none = script(f.dir, "undo\n");
    EXPECT_EQ(none.exit_code, 2);
    EXPECT_THAT(none.err, HasSubstr("nothing to undo"));
}

TEST(Viewer, TheWindowUnderXvfbRunsTheSameScriptAndDrawsTheUi)
{
    if (!have_xvfb())
        GTEST_SKIP() << "xvfb-run is not installed (scripts/setup.sh installs it)";
    const Frame f;
    ASSERT_EQ(cli("delete " + quoted(f.scan) + " " + quoted(f.dir / "cli.ply") + " --polygon '" +
                      kLasso + "' --camera " + quoted(f.camera) + " -q",
                  f.dir)
                  .exit_code,
              0);
    const CliRun r = script(f.dir,
                            "open " + f.scan.string() + "\nsize 320 240\nscreenshot " +
                                (f.dir / "small.png").string() +
                                "\nshow axes on\nshow lines on\nstep "
                                "despike\nundo\ncamera " +
                                f.camera.string() + "\nselect lasso " + kLasso + "\nscreenshot " +
                                (f.dir / "sel.png").string() + "\ndelete\nstatus\nexport " +
                                (f.dir / "view.ply").string() + "\n",
                            true);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto st = statuses(r.out);
    ASSERT_EQ(st.size(), 1u);
    EXPECT_EQ(st[0]["window"], true) << "the GLFW window, not the offscreen context";
    EXPECT_TRUE(same_bytes(f.dir / "view.ply", f.dir / "cli.ply"));
    const Image small = io::read_image(f.dir / "small.png");
    EXPECT_EQ(small.width, 320) << "size resizes the window too";
    EXPECT_EQ(small.height, 240);
    const Image shot = io::read_image(f.dir / "sel.png");
    EXPECT_EQ(shot.width, 640);
    EXPECT_EQ(shot.height, 480);
    std::size_t red = 0;
    for (int y = 0; y < shot.height; ++y)
        for (int x = 0; x < shot.width; ++x)
            red += shot.at(x, y) == Rgb8{230, 30, 30};
    EXPECT_GT(red, 5000u) << "the selection is drawn in its mark color";
}

TEST(Render, TheCommandWritesAPictureOfTheScan)
{
    const Frame f;
    const CliRun r = cli("render " + quoted(f.scan) + " " + quoted(f.dir / "a.png") + " --camera " +
                             quoted(f.camera) + " --json",
                         f.dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["params"]["width"], 640);
    EXPECT_EQ(j["input_points"], io::read_scan(f.scan).size());
    EXPECT_TRUE(j.contains("ms"));
    const Image image = io::read_image(f.dir / "a.png");
    EXPECT_EQ(image.width, 640);
    EXPECT_GT(not_background(image), 640u * 480u / 2) << "a depth frame fills the view";
    EXPECT_EQ(cli("render " + quoted(f.scan) + " " + quoted(f.dir / "a.tif"), f.dir).exit_code, 1);
    EXPECT_EQ(
        cli("render " + quoted(f.scan) + " " + quoted(f.dir / "b.png") + " --draw mesh", f.dir)
            .exit_code,
        2)
        << "a scan has no faces to draw";
    EXPECT_FALSE(std::filesystem::exists(f.dir / "b.png"));
}

} // namespace
} // namespace colorsurf::test
