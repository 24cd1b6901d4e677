// SPDX-License-Identifier: MIT
// Pose files: where a scan goes in the world, as the tools of the field write it.
//   - a 4x4 matrix, row by row (CloudCompare's -APPLY_TRANS file, Open3D's and MeshLab's text
//     matrices): 16 numbers, or 12 (3x4, the row 0 0 0 1 implied);
//   - a Stanford .conf (the 3D Scanning Repository's alignments): "bmesh NAME tx ty tz qx qy qz
//     qw" lines ("mesh" too), "camera ..." lines ignored;
//   - one such entry without its words: 7 numbers tx ty tz qx qy qz qw.
// Numbers may be separated by spaces, commas or semicolons, wrapped in brackets; '#' starts a
// comment. A pose maps the scan's points into the world: world = R·p + t.
#pragma once

#include "colorsurf/core/types.h"
#include "colorsurf/io/file.h"

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace colorsurf::io
{

/// One entry of a Stanford .conf: the scan's file name as written and its pose.
struct PoseEntry
{
    std::string name;
    Mat4d pose;
};

/// The entries of a Stanford .conf, in file order; empty for a file of plain numbers.
/// \throws ParseError naming `source` and the line for a malformed entry.
std::vector<PoseEntry> parse_pose_entries(std::string_view text,
                                          const std::filesystem::path& source);

/// The pose a file gives. A .conf gives the entry named `entry` (a scan's file name, matched
/// whole or by its last path component), or its only entry when `entry` is empty.
/// \throws ParseError naming `source` (and the line) for a file that is none of the forms, a
/// matrix that is not affine or not finite, a zero quaternion, an entry not found (listing
/// those there are) or several entries and no `entry`.
Mat4d parse_pose(std::string_view text, const std::filesystem::path& source,
                 std::string_view entry = {});
Mat4d read_pose(const std::filesystem::path& path, std::string_view entry = {});
/// The pose `path` gives the scan `scan`: a .conf's entry of the scan's name when it has several,
/// else the file's one pose (what `transform --pose` and `register --init` read).
Mat4d read_pose_of(const std::filesystem::path& path, const std::filesystem::path& scan);

/// The 4x4 matrix as four lines of four numbers (the form read_pose() reads first), each
/// number with the digits that read back to the same double.
std::string pose_to_text(const Mat4d& pose);
void write_pose(const Mat4d& pose, AtomicWriter& out);

} // namespace colorsurf::io
