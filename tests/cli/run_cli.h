// SPDX-License-Identifier: MIT
// Runs the colorsurf command line as a user would, for the CLI tests: exit code, output, time.
#pragma once

#include "support/test_util.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <sys/wait.h>

namespace colorsurf::test
{

struct CliRun
{
    /// The exit code; 124 when the command ran past its time limit (a hang), 128 + N when signal
    /// N killed it, -1 when it could not be started.
    int exit_code = -1;
    std::string out;
    std::string err;
    double seconds = 0.0;
};

/// Runs `PROGRAM ARGS` through the shell (so ARGS may quote and redirect) with stdin from
/// /dev/null, stderr captured through a file in `dir`, and `timeout_seconds` before it is killed.
/// `shell_prefix` runs first in the same shell ("ulimit -v 2097152 && exec ").
inline CliRun run_program(const std::string& program, const std::string& args, const TempDir& dir,
                          int timeout_seconds = 120, const std::string& shell_prefix = "")
{
    const auto err_file = dir / "stderr.txt";
    const std::string command = shell_prefix + "timeout -k 5 " + std::to_string(timeout_seconds) +
                                " " + program + " " + args + " 2>'" + err_file.string() +
                                "' </dev/null";
    CliRun r;
    const auto start = std::chrono::steady_clock::now();
    FILE* pipe = ::popen(command.c_str(), "r");
    if (!pipe)
        return r;
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0)
        r.out.append(buf, n);
    const int status = ::pclose(pipe);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.err = read_file(err_file);
    return r;
}

#ifdef COLORSURF_CLI
/// Runs `colorsurf ARGS` (run_program).
inline CliRun run_cli(const std::string& args, const TempDir& dir, int timeout_seconds = 120,
                      const std::string& shell_prefix = "")
{
    return run_program(COLORSURF_CLI, args, dir, timeout_seconds, shell_prefix);
}
#endif

/// The command of a registered step: its key with '-' for '_' ("smooth_mesh": smooth-mesh).
inline std::string command_of(std::string_view key)
{
    std::string name(key);
    for (char& c : name)
        c = c == '_' ? '-' : c;
    return name;
}

/// A path quoted for the shell.
inline std::string quoted(const std::filesystem::path& p)
{
    std::string out = "'";
    for (const char c : p.string())
        out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

} // namespace colorsurf::test
