// SPDX-License-Identifier: MIT
// Helpers shared by the tests: temporary files and directories.
#pragma once

#include "colorsurf/core/scan_cloud.h"

#include <array>
#include <cstdlib>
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

/// The two scan modes of SPEC §2, for tests that run on both.
inline constexpr std::array kScanModes{ScanMode::Translating, ScanMode::Rotating};

/// L1 distance of two colors (SPEC §5, thesis eq. 3.8), written independently of scan/.
inline int color_l1(const Rgb8& a, const Rgb8& b)
{
    return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
}

/// A fixture file's name without its extension ("ptx_bad_point.ptx" -> "ptx_bad_point"), a valid
/// name for a parameterized test over fixtures whose parameter has a `name` member.
template <class Param>
std::string fixture_name(const Param& info)
{
    const std::string name = info.param.name;
    return name.substr(0, name.find('.'));
}

} // namespace colorsurf::test
