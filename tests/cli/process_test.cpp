// SPDX-License-Identifier: MIT
// The whole job as a user runs it (issue 30): `colorsurf process` with no flags on the built-in
// sample, each synthetic scanner and scans with gaps comes out whole; its report adds up; every
// file it writes loads in our readers and in real ones (assimp, OpenCASCADE, ezdxf); report.html
// works in a headless browser (Debian's chromium) without the network; Ctrl-C leaves nothing.
#include "cli/run_cli.h"
#include "colorsurf/io/image.h"
#include "colorsurf/io/io.h"
#include "colorsurf/synth/depth_frame.h"
#include "colorsurf/synth/synth.h"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

#ifdef COLORSURF_WITH_ASSIMP
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#endif
#ifdef COLORSURF_WITH_OCCT
#include <IGESControl_Reader.hxx>
#endif

namespace colorsurf
{
namespace
{

using test::quoted;
using test::run_cli;
using testing::HasSubstr;

nlohmann::json parse(const std::string& text)
{
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << text.substr(0, 400);
    return j;
}

nlohmann::json info(const std::filesystem::path& file, const test::TempDir& dir)
{
    const auto r = run_cli("info " + quoted(file) + " --json", dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return parse(r.out);
}

// The names of the steps, in order.
std::vector<std::string> names_of(const nlohmann::json& steps)
{
    std::vector<std::string> names;
    for (const auto& s : steps)
        names.push_back(s["name"]);
    return names;
}

bool is_write(const std::string& name)
{
    return name.rfind("write ", 0) == 0;
}

#ifdef COLORSURF_WITH_ASSIMP
// The triangles assimp reads from `file`.
std::size_t assimp_faces(const std::filesystem::path& file)
{
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(file.string(), aiProcess_JoinIdenticalVertices);
    EXPECT_NE(scene, nullptr) << file << ": " << importer.GetErrorString();
    if (!scene)
        return 0;
    std::size_t faces = 0;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m)
        faces += scene->mMeshes[m]->mNumFaces;
    return faces;
}
#endif

// A pipeline file `p2.json` holding `pipeline` is refused as bad input (exit 2) with a message
// holding `message`, before any work: no output directory.
void expect_refused(const test::TempDir& dir, std::string_view pipeline, std::string_view message)
{
    test::write_file(dir / "p2.json", pipeline);
    const auto r = run_cli(
        "process -o " + quoted(dir / "refused") + " --pipeline " + quoted(dir / "p2.json"), dir);
    EXPECT_EQ(r.exit_code, 2) << pipeline;
    EXPECT_THAT(r.err, HasSubstr(std::string(message))) << pipeline;
    EXPECT_FALSE(std::filesystem::exists(dir / "refused")) << pipeline;
}

struct Input
{
    const char* name;
    const char* synth; ///< `colorsurf synth` flags for the input; null: no input (the sample)
};

class ProcessInput : public testing::TestWithParam<Input>
{
};

// Run with no flag but the outputs: every step of the default job runs, the counts add up,
// the result is as whole as the full-resolution mesh of the same input (no area lost, no new
// hole), keeps its colors, and every file loads in our reader and in assimp.
TEST_P(ProcessInput, ComesOutWholeAndItsReportAddsUp)
{
    const Input in = GetParam();
    test::TempDir dir;
    std::string input;
    if (in.synth)
    {
        const auto r = run_cli("synth " + quoted(dir / "in.ply") + " " + in.synth + " -q", dir);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        input = quoted(dir / "in.ply") + " ";
    }
    const auto r = run_cli("process " + input + "-o " + quoted(dir / "out") + " --json", dir, 400);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = parse(r.out);
    const nlohmann::json report = parse(test::read_file(dir / "out" / "report.json"));
    ASSERT_EQ(report["steps"], j["steps"]);
    const nlohmann::json& steps = j["steps"];
    const std::vector<std::string> names = names_of(steps);
    EXPECT_THAT(names, testing::IsSupersetOf({"delete broken lines", "despike", "mesh", "decimate",
                                              "write ply", "write glb", "write stl"}));
    EXPECT_EQ(names.front(), in.synth ? "read" : "synthesize");

    // Each step starts from what the one before it left; every file holds the result.
    std::size_t points = steps[0]["output_points"], faces = 0;
    EXPECT_EQ(j["input_points"].get<std::size_t>(), points);
    for (std::size_t i = 1; i < steps.size(); ++i)
    {
        const auto& s = steps[i];
        EXPECT_EQ(s["input_points"].get<std::size_t>(), points) << s.dump();
        if (is_write(names[i]))
        {
            EXPECT_EQ(s["output_points"].get<std::size_t>(), points) << s.dump();
            continue;
        }
        EXPECT_EQ(s["input_faces"].get<std::size_t>(), faces) << s.dump();
        points = s["output_points"];
        faces = s["output_faces"];
    }
    EXPECT_EQ(j["output_points"].get<std::size_t>(), points);
    EXPECT_EQ(j["output_faces"].get<std::size_t>(), faces);
    EXPECT_GT(faces, 1000u);

    // As whole as every point of the cleaned scan meshed (broken lines and spikes deleted, as
    // the job does; a spike's faces are area no surface has): the same area within 3 %, no more
    // boundary loops.
    const auto scan = in.synth ? dir / "in.ply" : dir / "out" / "sample.asc";
    for (const std::string& command :
         {"delete-broken-lines " + quoted(scan) + " " + quoted(dir / "c1.ply"),
          "despike " + quoted(dir / "c1.ply") + " " + quoted(dir / "c2.ply"),
          "mesh " + quoted(dir / "c2.ply") + " " + quoted(dir / "full.ply")})
        ASSERT_EQ(run_cli(command + " -q", dir).exit_code, 0) << command;
    const nlohmann::json full = info(dir / "full.ply", dir)["mesh"];
    const nlohmann::json result =
        info(dir / "out" / (scan.stem().string() + "_processed.ply"), dir);
    EXPECT_NEAR(result["mesh"]["area"].get<double>() / full["area"].get<double>(), 1.0, 0.03);
    EXPECT_LE(result["mesh"]["boundary_loops"], full["boundary_loops"]);
    EXPECT_EQ(result["mesh"]["non_manifold_edges"], 0);
    EXPECT_TRUE(result["colors"].get<bool>());
    EXPECT_LE(faces, full["faces"].get<std::size_t>() / 3); // decimated: a quarter by default

    // The result against the input: near it in shape and in color.
    const nlohmann::json& q = j["quality"];
    ASSERT_TRUE(q.is_object()) << j.dump().substr(0, 400);
    EXPECT_LT(q["a_to_b"]["mean"].get<double>(), 0.5 * result["median_spacing"].get<double>());
    EXPECT_LT(q["color_error"]["mean"].get<double>(), 8.0);

    for (const std::string& name : names)
    {
        if (!is_write(name) || name == "write asc")
            continue;
        const std::string ext = name.substr(6);
        const auto file = dir / "out" / (scan.stem().string() + "_processed." + ext);
        const io::Geometry g = io::read(file);
        EXPECT_EQ(g.faces.size(), faces) << file;
        if (ext != "stl")
        {
            EXPECT_EQ(g.points.size(), points) << file;
        }
        EXPECT_TRUE(g.points.has_colors() || ext == "stl") << file;
#ifdef COLORSURF_WITH_ASSIMP
        EXPECT_EQ(assimp_faces(file), faces) << file;
#endif
    }
    const std::string html = test::read_file(dir / "out" / "report.html");
    for (const std::string& name : names)
        EXPECT_THAT(html, HasSubstr(">" + name + "<"));
}

INSTANTIATE_TEST_SUITE_P(
    Scans, ProcessInput,
    testing::Values(Input{"sample", nullptr}, Input{"turntable", "--mode rotating"},
                    Input{"laser", "--mode translating --object flowerpot"},
                    Input{"depth", "--mode depth"},
                    Input{"gaps", "--mode translating --broken-lines 12 --spikes 0.01"},
                    Input{"depth_dropouts", "--mode depth --dropouts 0.2 --seed 7"}),
    [](const testing::TestParamInfo<Input>& i) { return std::string(i.param.name); });

// The CAD formats of the job: IGES read by OpenCASCADE, DXF audited by ezdxf, OBJ and VRML by
// our readers, from a pipeline file's "export".
TEST(Process, ExportsTheFormatsThePipelineFileLists)
{
    test::TempDir dir;
    test::write_file(dir / "p.json",
                     R"({"decimate": {"faces": 3000}, "export": ["igs", "dxf", "obj", "wrl"]})");
    const auto r = run_cli("process -o " + quoted(dir / "out") + " --pipeline " +
                               quoted(dir / "p.json") + " --json --no-pictures --no-comparison",
                           dir, 400);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = parse(r.out);
    EXPECT_THAT(names_of(j["steps"]),
                testing::IsSupersetOf({"write igs", "write dxf", "write obj", "write wrl"}));
    EXPECT_THAT(names_of(j["steps"]), testing::Not(testing::Contains("write ply")));
    EXPECT_EQ(j["pipeline"]["export"], nlohmann::json({"igs", "dxf", "obj", "wrl"}));
    const std::size_t faces = j["output_faces"];
    EXPECT_LE(faces, 3000u);
    EXPECT_EQ(io::read(dir / "out" / "sample_processed.obj").faces.size(), faces);
#ifdef COLORSURF_WITH_ASSIMP
    EXPECT_EQ(assimp_faces(dir / "out" / "sample_processed.obj"), faces);
#endif
    EXPECT_EQ(io::read(dir / "out" / "sample_processed.wrl").faces.size(), faces);
#ifdef COLORSURF_WITH_OCCT
    IGESControl_Reader reader;
    ASSERT_EQ(reader.ReadFile((dir / "out" / "sample_processed.igs").c_str()), IFSelect_RetDone);
    EXPECT_EQ(static_cast<std::size_t>(reader.NbRootsForTransfer()), faces);
#endif
    const std::string python = "/usr/bin/python3";
    const auto audit = test::run_program(python,
                                         quoted(test::data_dir() / ".." / "io" / "dxf_audit.py") +
                                             " " + quoted(dir / "out" / "sample_processed.dxf"),
                                         dir);
    ASSERT_EQ(audit.exit_code, 0) << audit.out << audit.err;
    EXPECT_THAT(audit.out, HasSubstr("\"audit_errors\": []"));

    // A format that holds no mesh, or none at all, is the file's error (exit 2), before any work.
    expect_refused(dir, R"({"export": ["asc"]})", "p2.json: export");
}

// Levels of detail from the pipeline file: each a share of the result's faces, a file each, and
// in a GLB all levels as nodes of the one file; a job without a mesh refuses them up front.
TEST(Process, WritesTheLevelsOfDetailThePipelineFileAsksFor)
{
    test::TempDir dir;
    test::write_file(dir / "p.json", R"({"lod": [0.5, 0.2], "export": ["ply", "glb"]})");
    const auto r = run_cli("process -o " + quoted(dir / "out") + " --pipeline " +
                               quoted(dir / "p.json") + " --json --no-pictures --no-comparison",
                           dir, 400);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = parse(r.out);
    const std::size_t faces = j["output_faces"];
    ASSERT_EQ(j["lod"].size(), 2u);
    std::size_t previous = faces;
    for (std::size_t k = 0; k < 2; ++k)
    {
        const nlohmann::json& level = j["lod"][k];
        const double ratio = level["ratio"];
        const std::size_t n = level["output_faces"];
        EXPECT_NEAR(double(n), ratio * double(faces), 0.01 * double(faces)) << level.dump();
        EXPECT_LT(n, previous);
        previous = n;
        const auto file = dir / "out" / ("sample_processed_lod" + std::to_string(k + 1) + ".ply");
        EXPECT_EQ(io::read(file).faces.size(), n) << file;
        EXPECT_LT(level["quality"]["color_error"]["mean"].get<double>(), 8.0);
    }
    // The GLB: three meshes, the first node listing the others (MSFT_lod); a reader that does
    // not know the extension (assimp) sees the result.
    const std::string glb = test::read_file(dir / "out" / "sample_processed.glb");
    ASSERT_GT(glb.size(), 20u);
    std::uint32_t json_length = 0;
    std::memcpy(&json_length, glb.data() + 12, 4);
    const auto doc = nlohmann::json::parse(glb.substr(20, json_length));
    EXPECT_EQ(doc["meshes"].size(), 3u);
    EXPECT_EQ(doc["nodes"][0]["extensions"]["MSFT_lod"]["ids"], nlohmann::json::array({1, 2}));
#ifdef COLORSURF_WITH_ASSIMP
    EXPECT_EQ(assimp_faces(dir / "out" / "sample_processed.glb"), faces);
#endif
    expect_refused(dir, R"({"mesh": false, "lod": [0.5]})", "\"lod\"");
}

// report.html in Debian's chromium, headless: the page's own check ("#selftest") finds every
// picture loaded, the 3D view drawn, no script error and no request beyond the file; a
// screenshot of the page is not blank.
TEST(Process, ReportOpensInAHeadlessBrowser)
{
    const std::string chromium = "/usr/bin/chromium";
    ASSERT_TRUE(std::filesystem::exists(chromium))
        << "no " << chromium << " (scripts/setup.sh installs Debian's chromium)";
    test::TempDir dir;
    ASSERT_EQ(run_cli("synth " + quoted(dir / "d.ply") + " --mode depth -q", dir).exit_code, 0);
    const auto r = run_cli(
        "process " + quoted(dir / "d.ply") + " -o " + quoted(dir / "out") + " --json", dir, 400);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = parse(r.out);
    const auto html = dir / "out" / "report.html";
    const std::string flags = "--headless --no-sandbox --disable-dev-shm-usage "
                              "--use-angle=swiftshader --enable-unsafe-swiftshader "
                              "--no-first-run --user-data-dir=" +
                              quoted(dir / "profile") + " --virtual-time-budget=10000 ";
    const auto dom = test::run_program(
        chromium,
        flags + "--dump-dom " +
            test::quoted(std::filesystem::path("file://" + html.string() + "#selftest")),
        dir, 120);
    ASSERT_EQ(dom.exit_code, 0) << dom.err.substr(0, 2000);
    const std::string open = "<pre id=\"selftest\" hidden=\"\">";
    const std::size_t at = dom.out.find(open);
    ASSERT_NE(at, std::string::npos) << dom.out.substr(0, 400);
    const std::size_t end = dom.out.find("</pre>", at);
    const nlohmann::json check = parse(dom.out.substr(at + open.size(), end - at - open.size()));
    // Input, result, a before/after pair for each of the 4 steps, the 3 columns of Fig 6.9.
    EXPECT_GE(check["images"].get<int>(), 2 + 2 * 4 + 3) << check.dump();
    EXPECT_EQ(check["images_loaded"], check["images"]) << check.dump();
    EXPECT_EQ(check["external"], nlohmann::json::array()) << check.dump();
    EXPECT_EQ(check["errors"], nlohmann::json::array()) << check.dump();
    EXPECT_EQ(check["step_rows"].get<std::size_t>(), j["steps"].size());
    ASSERT_TRUE(check["canvas"]["present"].get<bool>()) << check.dump();
    const double canvas_pixels =
        check["canvas"]["width"].get<double>() * check["canvas"]["height"].get<double>();
    EXPECT_GT(check["canvas"]["drawn_pixels"].get<double>(), 0.05 * canvas_pixels) << check.dump();

    const auto shot = dir / "page.png";
    const auto s =
        test::run_program(chromium,
                          flags + "--window-size=1280,2000 --screenshot=" + quoted(shot) + " " +
                              test::quoted(std::filesystem::path("file://" + html.string())),
                          dir, 120);
    ASSERT_EQ(s.exit_code, 0) << s.err.substr(0, 2000);
    const Image page = io::read_image(shot);
    std::size_t inked = 0, n = 0;
    for (int y = 0; y < page.height; y += 4)
        for (int x = 0; x < page.width; x += 4, ++n)
        {
            const Rgb8 c = page.at(x, y);
            inked += (c.r < 235 || c.g < 235 || c.b < 235) ? 1 : 0;
        }
    EXPECT_GT(static_cast<double>(inked) / static_cast<double>(n), 0.10);
}

// --no-pictures: the page says why and holds no picture; the table and the 3D view stay.
TEST(Process, NoPicturesLeavesThePicturesOut)
{
    test::TempDir dir;
    const auto r = run_cli("process -o " + quoted(dir / "out") + " --no-pictures -q", dir, 400);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string html = test::read_file(dir / "out" / "report.html");
    EXPECT_THAT(html, HasSubstr("No pictures: --no-pictures"));
    EXPECT_THAT(html, testing::Not(HasSubstr("<img")));
    EXPECT_THAT(html, HasSubstr("<table class=\"steps\">"));
    EXPECT_THAT(html, HasSubstr("id=\"view3d\""));
}

// A write that fails (report.html's place taken by a directory) leaves the outputs of the run
// before as they were, and none of this run's: every output is committed together.
TEST(Process, AFailedWriteLeavesThePreviousOutputs)
{
    test::TempDir dir;
    const auto r = run_cli("process -o " + quoted(dir / "out") + " --no-pictures -q", dir, 400);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string mesh = test::read_file(dir / "out" / "sample_processed.ply");
    const std::string json = test::read_file(dir / "out" / "report.json");
    std::filesystem::remove(dir / "out" / "report.html");
    std::filesystem::create_directory(dir / "out" / "report.html");
    const auto again =
        run_cli("process -o " + quoted(dir / "out") + " --no-pictures --faces 5000 -q", dir, 400);
    EXPECT_EQ(again.exit_code, 2) << again.err;
    EXPECT_THAT(again.err, HasSubstr("report.html"));
    EXPECT_EQ(test::read_file(dir / "out" / "sample_processed.ply"), mesh);
    EXPECT_EQ(test::read_file(dir / "out" / "report.json"), json);
    for (const auto& e : std::filesystem::directory_iterator(dir / "out"))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

// Ctrl-C in the middle of the job: the command stops at once and leaves no output, not even
// the output directory.
TEST(Process, CtrlCLeavesNoPartialOutput)
{
    test::TempDir dir;
    ASSERT_EQ(
        run_cli("synth " + quoted(dir / "d.ply") + " --mode depth --width 1280 --height 960 -q",
                dir)
            .exit_code,
        0);
    const std::string command = std::string(COLORSURF_CLI) + " process " + quoted(dir / "d.ply") +
                                " -o " + quoted(dir / "out") + " -q";
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0)
    {
        ::execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    ::kill(pid, SIGINT);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT)
        << "status " << status << " (the job finished before Ctrl-C: make the frame larger)";
    EXPECT_FALSE(std::filesystem::exists(dir / "out"));
    std::size_t left = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir.path()))
        left += e.path().filename().string().find(".tmp") != std::string::npos ? 1 : 0;
    EXPECT_EQ(left, 0u);
}

// An unorganized cloud (issue 31) as an ASCII PCD: `cloud`'s points in a random order, moved by
// `shift`, with VIEWPOINT shift (the sensor where the points' frame had its origin).
void write_unorganized_pcd(const std::filesystem::path& path, const ScanCloud& cloud,
                           const Vec3f& shift)
{
    std::vector<std::size_t> order(cloud.size());
    for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = i;
    std::mt19937_64 rng(23);
    std::shuffle(order.begin(), order.end(), rng);
    std::string text = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\n"
                       "COUNT 1 1 1 1\nWIDTH " +
                       std::to_string(cloud.size()) + "\nHEIGHT 1\nVIEWPOINT " +
                       std::to_string(shift.x()) + " " + std::to_string(shift.y()) + " " +
                       std::to_string(shift.z()) + " 1 0 0 0\nPOINTS " +
                       std::to_string(cloud.size()) + "\nDATA ascii\n";
    char line[128];
    for (const std::size_t i : order)
    {
        const Vec3f p = cloud.positions[i] + shift;
        const Rgb8 c = cloud.colors[i];
        std::snprintf(line, sizeof line, "%.9g %.9g %.9g %u\n", p.x(), p.y(), p.z(),
                      unsigned(c.r) << 16 | unsigned(c.g) << 8 | unsigned(c.b));
        text += line;
    }
    test::write_file(path, text);
}

// `process` on an unorganized cloud: without a sensor pose it reconstructs (the line steps
// skipped by name), with a PCD's VIEWPOINT it organizes; the report says which and why.
TEST(Process, RoutesAnUnorganizedCloudByItsSensorPose)
{
    test::TempDir dir;
    synth::SynthParams sp;
    sp.object = synth::SynthObject::Sphere;
    sp.lines = 120;
    sp.points_per_line = 60;
    write_unorganized_pcd(dir / "sphere.pcd", synth::synthesize(sp).cloud, Vec3f::Zero());
    auto r = run_cli("process " + quoted(dir / "sphere.pcd") + " -o " + quoted(dir / "a") +
                         " --no-pictures --no-comparison --json",
                     dir, 400);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    nlohmann::json j = parse(r.out);
    EXPECT_EQ(j["route"]["route"], "reconstruct");
    EXPECT_THAT(j["route"]["reason"].get<std::string>(), HasSubstr("no sensor pose"));
    EXPECT_THAT(r.err, HasSubstr("\"despike\" skipped"));
    EXPECT_THAT(r.err, HasSubstr("\"mesh\" replaced by \"reconstruct\""));
    EXPECT_THAT(names_of(j["steps"]), testing::IsSupersetOf({"reconstruct", "decimate"}));
    const io::Geometry mesh = io::read(dir / "a" / "sphere_processed.ply");
    EXPECT_GT(mesh.faces.size(), 2000u);

    synth::DepthFrameParams dp;
    dp.width = 160;
    dp.height = 120;
    write_unorganized_pcd(dir / "frame.pcd", synth::synthesize_depth_frame(dp).cloud,
                          Vec3f(1.0f, 2.0f, -3.0f));
    r = run_cli("process " + quoted(dir / "frame.pcd") + " -o " + quoted(dir / "b") +
                    " --no-pictures --no-comparison --json",
                dir, 400);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    j = parse(r.out);
    EXPECT_EQ(j["route"]["route"], "organize");
    EXPECT_THAT(names_of(j["steps"]),
                testing::IsSupersetOf({"organize", "despike", "mesh", "decimate"}));
    const auto organized =
        std::find_if(j["steps"].begin(), j["steps"].end(),
                     [](const nlohmann::json& s) { return s["name"] == "organize"; });
    ASSERT_NE(organized, j["steps"].end());
    EXPECT_GT((*organized)["output_lines"].get<std::size_t>(), 100u);
    EXPECT_EQ((*organized)["merged"].get<std::size_t>(), 0u);
    EXPECT_EQ((*organized)["params"]["viewpoint"], nlohmann::json::array({1.0, 2.0, -3.0}));
}

} // namespace
} // namespace colorsurf
