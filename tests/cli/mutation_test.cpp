// SPDX-License-Identifier: MIT
// A mutation fuzz of the whole command line (issue 11): random mutations of good files of every
// format through `info`, `convert` and `process`. Whatever the bytes, the tool exits 0, 1 or 2
// (never a signal, never 3, an internal error), says why when it fails, finishes in time and
// leaves no temporary file behind. The run count is COLORSURF_MUTATION_RUNS (default 240; the
// counts of the last full run are in docs/RELIABILITY.md).
#include "run_cli.h"
#include "support/test_util.h"

#include <cstdlib>
#include <gtest/gtest.h>
#include <random>
#include <vector>

namespace colorsurf
{
namespace mutation
{

using test::quoted;

struct Seed
{
    std::string extension;
    std::string bytes;
    bool points; ///< a scan process can run on (scan lines)
};

std::vector<Seed> seeds(const test::TempDir& dir)
{
    std::vector<Seed> out;
    for (const auto& e : std::filesystem::directory_iterator(test::data_dir() / "good"))
        out.push_back({e.path().extension().string(), test::read_file(e.path()), false});
    // Small scans with lines, colors and intensity in the scan formats.
    for (const char* ext : {".asc", ".ply", ".ptx", ".pcd", ".csv"})
    {
        const auto path = dir / (std::string("seed") + ext);
        const auto r =
            test::run_cli("synth " + quoted(path) + " --lines 12 --points-per-line 30 -q", dir);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        out.push_back({ext, test::read_file(path), true});
    }
    return out;
}

// One to eight random edits of the kinds that break parsers: flipped and special bytes, cut,
// repeated and deleted ranges, numbers at the edges of their types.
std::string mutate(std::string s, std::mt19937_64& rng)
{
    static const char* const kTokens[] = {
        "0",  "-1",   "nan",          "inf", "1e308", "4294967296",           "-0", "1e-320", " ",
        "\n", "\r\n", "\xEF\xBB\xBF", "\0",  "255",   "99999999999999999999", ",",  ";"};
    auto pick = [&](std::size_t n)
    { return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
    const std::size_t edits = 1 + pick(8);
    for (std::size_t e = 0; e < edits; ++e)
    {
        const std::size_t at = pick(s.size() + 1);
        switch (pick(6))
        {
        case 0: // flip a bit
            if (at < s.size())
                s[at] = static_cast<char>(s[at] ^ (1 << pick(8)));
            break;
        case 1: // a token in
        {
            const char* t = kTokens[pick(std::size(kTokens))];
            s.insert(at, t[0] == '\0' ? std::string(1, '\0') : std::string(t));
            break;
        }
        case 2: // a range out
            s.erase(at, pick(64) + 1);
            break;
        case 3: // a range repeated
            if (at < s.size())
            {
                const std::string piece = s.substr(at, pick(256) + 1);
                s.insert(at, piece);
            }
            break;
        case 4: // cut short
            s.resize(at);
            break;
        default: // a byte replaced by a random one
            if (at < s.size())
                s[at] = static_cast<char>(pick(256));
            break;
        }
    }
    return s;
}

TEST(MutationFuzz, NoSignalNoInternalErrorNoHangNoTemporaryFile)
{
    test::TempDir dir;
    const std::vector<Seed> all = seeds(dir);
    ASSERT_GE(all.size(), 10u);
    const char* env = std::getenv("COLORSURF_MUTATION_RUNS");
    const int runs = env ? std::atoi(env) : 240;
    std::mt19937_64 rng(20261220);
    int failures = 0, rejected = 0;
    for (int i = 0; i < runs; ++i)
    {
        const Seed& seed = all[static_cast<std::size_t>(i) % all.size()];
        test::TempDir work;
        const auto in = work / ("in" + seed.extension);
        test::write_file(in, mutate(seed.bytes, rng));
        const int kind = i % 3;
        const std::string command =
            kind == 0     ? "info " + quoted(in)
            : kind == 1   ? "convert " + quoted(in) + " " + quoted(work / "out.ply")
            : seed.points ? "process " + quoted(in) + " -o " + quoted(work / "out")
                          : "convert " + quoted(in) + " " + quoted(work / "out.obj");
        const test::CliRun r = test::run_cli(command + " -q", work, 60);
        const bool ok = r.exit_code == 0 || r.exit_code == 1 || r.exit_code == 2;
        rejected += r.exit_code == 2;
        std::size_t temporaries = 0;
        for (const auto& e : std::filesystem::recursive_directory_iterator(work.path()))
            temporaries += e.path().filename().string().find(".tmp") != std::string::npos;
        if (!ok || (r.exit_code != 0 && r.err.empty()) || temporaries > 0 || r.seconds > 30)
        {
            ++failures;
            const auto kept = std::filesystem::temp_directory_path() /
                              ("colorsurf_mutation_" + std::to_string(i) + seed.extension);
            std::filesystem::copy_file(in, kept, std::filesystem::copy_options::overwrite_existing);
            ADD_FAILURE() << "run " << i << ": " << command << " -> exit " << r.exit_code << " in "
                          << r.seconds << " s, " << temporaries << " temporaries; input kept as "
                          << kept << "\n"
                          << r.err;
        }
    }
    std::cout << runs << " runs, " << rejected << " rejected as bad input (exit 2), " << failures
              << " failures\n";
}

} // namespace mutation
} // namespace colorsurf
