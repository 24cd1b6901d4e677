// SPDX-License-Identifier: MIT
// Issue 27, the limits of what a command can be asked for: values whose output would not fit in
// memory are refused at once naming their flag (exit 1; the pipeline file's key, exit 2), memory
// that runs out is "out of memory" (exit 2), never "internal error"; what a format cannot hold is
// a warning and is not counted as written; a file compared with itself is at distance 0; a scan
// meshes alike in any unit.
//
// The memory cases run under `ulimit -v` (RLIMIT_AS, which colorsurf's limit honours), so that
// they are refused the same way on any machine and the old behaviour (minutes of work, then exit
// 3) stays within a small budget. The sanitizers reserve terabytes of address space at start-up,
// so those cases are skipped in that build.
#include "run_cli.h"
#include "support/test_util.h"

#include <chrono>
#include <cstdio>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <sys/wait.h>

#if defined(__SANITIZE_ADDRESS__)
#define COLORSURF_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define COLORSURF_TEST_SANITIZED 1
#endif
#endif

namespace colorsurf
{
namespace
{

using test::quoted;
using testing::HasSubstr;
using testing::Not;

#ifdef COLORSURF_TEST_SANITIZED
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

// `colorsurf ARGS` as run_cli runs it (stdin /dev/null, stderr kept, killed after 120 s), its
// address space limited to `kib` KiB (ulimit -v).
test::CliRun run_limited(const std::string& args, const test::TempDir& dir, long kib)
{
    return test::run_cli(args, dir, 120, "ulimit -v " + std::to_string(kib) + " && exec ");
}

constexpr long kTwoGiB = 2L << 20; // in KiB

std::string synth(const test::TempDir& dir, const std::string& name, const std::string& flags)
{
    const auto r = test::run_cli("synth " + quoted(dir / name) + " " + flags + " -q", dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return quoted(dir / name);
}

// A mesh of 3,960 faces (20 lines of 100 points).
std::string small_mesh(const test::TempDir& dir)
{
    const std::string scan = synth(dir, "t.asc", "--lines 20 --points-per-line 100");
    const auto r = test::run_cli("mesh " + scan + " " + quoted(dir / "t.ply") + " -q", dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return quoted(dir / "t.ply");
}

// One triangle and 1,000 points no face uses, far from it (ascii PLY).
std::string mostly_isolated(const test::TempDir& dir)
{
    std::mt19937 rng(27);
    std::uniform_real_distribution<float> u(-100.0f, 100.0f);
    std::string text = "ply\nformat ascii 1.0\nelement vertex 1003\nproperty float x\n"
                       "property float y\nproperty float z\nelement face 1\n"
                       "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
    for (int i = 0; i < 1000; ++i)
        text += std::to_string(u(rng)) + " " + std::to_string(u(rng)) + " " +
                std::to_string(u(rng)) + "\n";
    text += "3 0 1 2\n";
    test::write_file(dir / "mostly_isolated.ply", text);
    return quoted(dir / "mostly_isolated.ply");
}

// Before: each ran until the allocator failed ("internal error", exit 3), after minutes and
// many GB (fit --columns 1000000 wrote a 221 MB IGES from 1,800 points).
TEST(Limits, Issue27_AValueWhoseOutputWouldNotFitIsRefusedAtOnceNamingItsFlag)
{
    if (kSanitized)
        GTEST_SKIP() << "ulimit -v and the sanitizers' shadow memory do not mix";
    test::TempDir dir;
    const std::string mesh = small_mesh(dir);
    const std::string scan = synth(dir, "s.ply", "");
    struct Case
    {
        std::string args, message;
    };
    for (const Case& c :
         {Case{"subdivide " + mesh + " " + quoted(dir / "o.ply") + " --steps 8",
               "--steps: 8 would make 260 million faces (about 16.6 GB); at most 2.15 GB fit in "
               "this process's limit (ulimit -v)"},
          Case{"fit " + scan + " " + quoted(dir / "o.igs") + " --surface --columns 1000000",
               "--columns: 1000000 would make grids of 181 million points (about 18.1 GB)"},
          Case{"compare " + mesh + " " + mesh + " --samples 100000000",
               "--samples: 100000000 would make 200 million samples of the two surfaces (about "
               "9.6 GB)"}})
    {
        const auto r = run_limited(c.args, dir, kTwoGiB);
        EXPECT_EQ(r.exit_code, 1) << c.args << "\n" << r.err;
        EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
        EXPECT_LT(r.seconds, 10.0) << c.args << ": refused before the work, not after";
        EXPECT_FALSE(std::filesystem::exists(dir / "o.ply"));
        EXPECT_FALSE(std::filesystem::exists(dir / "o.igs"));
    }
    // From a pipeline file the key is named, and the file is the bad input (exit 2); nothing is
    // written.
    test::write_file(dir / "p.json", R"({"subdivide": {"steps": 8}, "decimate": false})");
    const auto r = run_limited("process " + quoted(dir / "t.asc") + " -o " + quoted(dir / "out") +
                                   " --pipeline " + quoted(dir / "p.json"),
                               dir, kTwoGiB);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("subdivide.steps: 8 would make 260 million faces"));
    EXPECT_LT(r.seconds, 10.0);
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "report.json"));
}

// Before: "colorsurf: internal error: std::bad_alloc", exit 3.
// A grid too large for a ScanCloud's 32-bit indices is refused naming the flags the user
// typed, not the synthesizer's struct fields.
TEST(Limits, AnOversizedSynthGridNamesItsFlags)
{
    test::TempDir dir;
    const auto scan = test::run_cli(
        "synth " + quoted(dir / "s.ply") + " --lines 100000 --points-per-line 100000", dir);
    EXPECT_EQ(scan.exit_code, 1);
    EXPECT_NE(scan.err.find("--lines * --points-per-line = 10000000000 exceeds"), std::string::npos)
        << scan.err;
    const auto frame = test::run_cli(
        "synth " + quoted(dir / "d.ply") + " --mode depth --width 100000 --height 100000", dir);
    EXPECT_EQ(frame.exit_code, 1);
    EXPECT_NE(frame.err.find("--width * --height = 10000000000 exceeds"), std::string::npos)
        << frame.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "s.ply") || std::filesystem::exists(dir / "d.ply"));
}

TEST(Limits, Issue27_MemoryThatRunsOutIsOutOfMemoryExitTwoNotAnInternalError)
{
    if (kSanitized)
        GTEST_SKIP() << "ulimit -v and the sanitizers' shadow memory do not mix";
    test::TempDir dir;
    const auto r =
        run_limited("synth " + quoted(dir / "x.ply") + " --lines 100000 --points-per-line 10000",
                    dir, 1L << 20);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("colorsurf: error: out of memory (this input with these "
                                 "parameters needs more than this process's limit of 1.07 GB, "
                                 "ulimit -v)"));
    EXPECT_THAT(r.err, Not(HasSubstr("internal error")));
    EXPECT_FALSE(std::filesystem::exists(dir / "x.ply"));
}

// Before: `convert` reported 1,003 output points and no warning; the STL held 3.
TEST(Limits, Issue27_AFormatThatHoldsFacesOnlyWarnsOfTheVerticesNoFaceUsesAndCountsWhatItWrote)
{
    test::TempDir dir;
    const std::string in = mostly_isolated(dir);
    for (const auto& [out, holds] : {std::pair<std::string, std::string>{"m.stl", "stl holds "
                                                                                  "triangles only"},
                                     {"m.igs", "iges writes a mesh as its faces alone"},
                                     {"m.dxf", "dxf writes a mesh as its faces alone"}})
    {
        const auto r = test::run_cli("convert " + in + " " + quoted(dir / out) + " --json", dir);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["input_points"], 1003) << out;
        EXPECT_EQ(j["output_points"], 3) << out;
        EXPECT_EQ(j["output_faces"], 1) << out;
        EXPECT_THAT(r.err,
                    HasSubstr(out + ": 1000 vertices used by no face not written (" + holds + ")"));
    }
    const auto back = test::run_cli("info " + quoted(dir / "m.stl") + " --json", dir);
    EXPECT_EQ(nlohmann::json::parse(back.out)["points"], 3);
    // A format that keeps every vertex says nothing and counts them all.
    const auto ply = test::run_cli("convert " + in + " " + quoted(dir / "m.obj") + " --json", dir);
    ASSERT_EQ(ply.exit_code, 0) << ply.err;
    EXPECT_EQ(nlohmann::json::parse(ply.out)["output_points"], 1003);
    EXPECT_THAT(ply.err, Not(HasSubstr("not written")));
}

// Before: Hausdorff 162 for this file against itself (168.6 on the file of the report): its
// stray vertices were sampled but measured to the faces.
TEST(Limits, Issue27_AFileComparedWithItselfIsAtDistanceZeroWhateverVerticesNoFaceUses)
{
    test::TempDir dir;
    const std::string in = mostly_isolated(dir);
    const std::string mesh = small_mesh(dir);
    for (const std::string& file : {in, mesh})
    {
        const auto r = test::run_cli("compare " + file + " " + file + " --json", dir);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["hausdorff"].get<double>(), 0.0) << file;
        EXPECT_EQ(j["mean_distance"].get<double>(), 0.0) << file;
    }
    const auto r = test::run_cli("compare " + in + " " + in + " --json", dir);
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["a_to_b"]["unused_vertices"], 1000);
    EXPECT_EQ(j["b_to_a"]["unused_vertices"], 1000);
    EXPECT_THAT(r.err, HasSubstr("1000 vertices used by no face, not compared"));
}

// Before: 1,560 faces at sizes 1e-9 to 1e12, none at 1e-12 and 1e15 ("check --max-edge"), and
// every normal 0 at both.
TEST(Limits, Issue27_AScanMeshesAlikeInAnyUnit)
{
    test::TempDir dir;
    for (const std::string size : {"1", "1e-30", "1e-12", "1e15", "1e30"})
    {
        const std::string scan =
            synth(dir, "u.asc", "--lines 20 --points-per-line 40 --size " + size);
        const auto r = test::run_cli("mesh " + scan + " " + quoted(dir / "m.obj") + " --json", dir);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_EQ(nlohmann::json::parse(r.out)["output_faces"], 1560) << size;
        EXPECT_THAT(r.err, Not(HasSubstr("made no triangle"))) << size;
        EXPECT_THAT(test::read_file(dir / "m.obj"), Not(HasSubstr("vn 0 0 0"))) << size;
    }
}

} // namespace
} // namespace colorsurf
