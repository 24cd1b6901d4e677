// SPDX-License-Identifier: MIT
// Helpers shared by the tests: temporary files and directories.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace colorsurf::test
{

/// A fresh directory under the system temp dir, removed with everything in it on destruction.
class TempDir
{
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(std::string_view name) const { return path_ / name; }

private:
    std::filesystem::path path_;
};

/// Writes `contents` to `path` (plain, not atomic; for fixtures).
void write_file(const std::filesystem::path& path, std::string_view contents);
/// Reads a whole file.
std::string read_file(const std::filesystem::path& path);

/// Directory of the checked-in fixtures (tests/data).
inline std::filesystem::path data_dir()
{
    return COLORSURF_TEST_DATA;
}

} // namespace colorsurf::test
