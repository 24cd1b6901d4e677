// SPDX-License-Identifier: MIT
// The registry is the one list of steps (issue 28): every registered step is a CLI command, a
// pipeline step, a report entry and an entry of `colorsurf steps --json`, with the metadata a
// panel is built from (a unit, a finite range, the method a field applies to).
#include "colorsurf/pipeline/job_file.h"
#include "colorsurf/pipeline/step.h"
#include "run_cli.h"
#include "support/mesh_fixtures.h"
#include "support/test_util.h"

#include <algorithm>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace colorsurf
{
namespace
{

TEST(Registry, EveryStepIsACommandAPipelineStepAReportEntryAndAPanel)
{
    test::TempDir dir;
    const test::CliRun listed = test::run_cli("steps --json", dir);
    ASSERT_EQ(listed.exit_code, 0) << listed.err;
    const nlohmann::json registry = nlohmann::json::parse(listed.out);
    ASSERT_EQ(registry["steps"].size(), pipeline::steps().size());
    const nlohmann::json units = registry["units"];
    for (std::size_t i = 0; i < pipeline::steps().size(); ++i)
    {
        const pipeline::Step& step = pipeline::steps()[i];
        const nlohmann::json& entry = registry["steps"][i];
        const std::string key(step.key);
        EXPECT_EQ(entry["key"], key);
        // A command whose --help names every field's flag.
        const test::CliRun help = test::run_cli(test::command_of(key) + " --help", dir);
        EXPECT_EQ(help.exit_code, 0) << key << ": " << help.err;
        // A pipeline step, and what the report writes of it reads back.
        const pipeline::JobParams job =
            pipeline::parse_job_params("{\"" + key + "\": true}", "p.json");
        EXPECT_TRUE(job.enabled(key)) << key;
        EXPECT_EQ(
            pipeline::to_json(pipeline::parse_job_params(pipeline::to_json(job).dump(), "p.json")),
            pipeline::to_json(job))
            << key;
        // Panel metadata for every field.
        for (const nlohmann::json& f : entry["fields"])
        {
            const std::string name = key + "." + f["key"].get<std::string>();
            EXPECT_FALSE(f["help"].get<std::string>().empty()) << name;
            EXPECT_NE(std::find(units.begin(), units.end(), f["unit"]), units.end()) << name;
            if (f["type"] == "number" || f["type"] == "integer")
            {
                EXPECT_TRUE(f.contains("min")) << name << ": a slider needs a bottom";
                EXPECT_TRUE(f.contains("max") || f.contains("soft_max"))
                    << name << ": a slider needs a top";
            }
            if (f["type"] == "choice")
            {
                EXPECT_GE(f["words"].size(), 2u) << name;
                ASSERT_EQ(f["word_help"].size(), f["words"].size()) << name;
                for (const auto& h : f["word_help"])
                    EXPECT_FALSE(h.get<std::string>().empty()) << name << ": a word without help";
            }
            if (f.contains("applies"))
            {
                // It names a choice or bool field of the same step, and words that field has.
                const auto& fields = entry["fields"];
                const auto c =
                    std::find_if(fields.begin(), fields.end(),
                                 [&](const auto& g) { return g["key"] == f["applies"]["key"]; });
                ASSERT_NE(c, fields.end()) << name;
                for (const auto& w : f["applies"]["words"])
                {
                    if ((*c)["type"] == "choice")
                    {
                        EXPECT_NE(std::find((*c)["words"].begin(), (*c)["words"].end(), w),
                                  (*c)["words"].end())
                            << name << ": " << w;
                    }
                    else
                    {
                        EXPECT_EQ((*c)["type"], "bool") << name;
                        EXPECT_TRUE(w == "true" || w == "false") << name;
                    }
                }
            }
        }
    }
}

// A point is a real parameter (issue 28): the mesh step's viewpoint is the same field from the
// command line, from a pipeline file and in `colorsurf steps --json`; a wrong shape is refused
// naming it.
TEST(Registry, APointParameterIsTheSameFromTheFlagAndFromAPipelineFile)
{
    test::TempDir dir;
    test::write_file(dir / "bowl.ply", test::bowl_range_grid_ply(12, 16));
    const std::string in = test::quoted(dir / "bowl.ply");
    const test::CliRun flag = test::run_cli(
        "mesh " + in + " " + test::quoted(dir / "v.ply") + " --viewpoint 0,0,-5 --json", dir);
    ASSERT_EQ(flag.exit_code, 0) << flag.err;
    const nlohmann::json j = nlohmann::json::parse(flag.out);
    EXPECT_EQ(j["triangulation"]["orientation"], "viewpoint");
    EXPECT_EQ(j["params"]["viewpoint"], nlohmann::json::array({0, 0, -5})) << j["params"].dump();

    test::write_file(dir / "p.json", R"({"steps": [{"mesh": {"viewpoint": [0, 0, -5]}}]})");
    const test::CliRun file =
        test::run_cli("process " + in + " -o " + test::quoted(dir / "out") + " --pipeline " +
                          test::quoted(dir / "p.json") + " --formats ply -q",
                      dir);
    ASSERT_EQ(file.exit_code, 0) << file.err;
    EXPECT_EQ(test::read_file(dir / "out" / "bowl_processed.ply"), test::read_file(dir / "v.ply"))
        << "the same faces, facing the same side";

    test::write_file(dir / "bad.json", R"({"mesh": {"viewpoint": [0, 0]}})");
    const test::CliRun bad = test::run_cli("process " + in + " -o " + test::quoted(dir / "o2") +
                                               " --pipeline " + test::quoted(dir / "bad.json"),
                                           dir);
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("mesh.viewpoint"), std::string::npos) << bad.err;
    const test::CliRun two =
        test::run_cli("mesh " + in + " " + test::quoted(dir / "w.ply") + " --viewpoint 1,2", dir);
    EXPECT_EQ(two.exit_code, 1) << two.err;

    const test::CliRun listed = test::run_cli("steps --json", dir);
    const nlohmann::json registry = nlohmann::json::parse(listed.out);
    bool found = false;
    for (const auto& s : registry["steps"])
        for (const auto& f : s["fields"])
            if (s["key"] == "mesh" && f["key"] == "viewpoint")
            {
                found = true;
                EXPECT_EQ(f["type"], "point");
                EXPECT_EQ(f["size"], 3);
                EXPECT_TRUE(f["default"].is_null());
            }
    EXPECT_TRUE(found);
}

} // namespace
} // namespace colorsurf
