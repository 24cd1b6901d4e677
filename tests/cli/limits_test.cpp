// SPDX-License-Identifier: MIT
// Issue 27, the limits of what a command can be asked for: a scan meshes alike in any unit.
#include "run_cli.h"
#include "support/test_util.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>

namespace colorsurf
{
namespace
{

using test::quoted;
using testing::HasSubstr;
using testing::Not;

std::string synth(const test::TempDir& dir, const std::string& name, const std::string& flags)
{
    const auto r = test::run_cli("synth " + quoted(dir / name) + " " + flags + " -q", dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return quoted(dir / name);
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
