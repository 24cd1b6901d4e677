// SPDX-License-Identifier: MIT
// PCD (Point Cloud Library): ascii, binary and binary_compressed; organized clouds (SPEC §1).
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/options.h"

#include <filesystem>
#include <optional>
#include <string_view>

namespace colorsurf::io
{

/// Parses a PCD v0.7 (and v0.6 without VIEWPOINT) file. Fields read: x y z, rgb / rgba (packed
/// in a float or uint32), intensity, normal_x normal_y normal_z; others skipped. An organized
/// cloud (HEIGHT > 1) gives one scan line per row; NaN points are missing samples, dropped with
/// their column kept in ScanCloud::sample_index. VIEWPOINT is the sensor pose: points stay as
/// stored (as in PCL and CloudCompare) unless options.apply_viewpoint, and a pose other than the
/// identity goes to `viewpoint`. In files colorsurf wrote, its translation is the global shift
/// (ScanCloud::origin). Bytes after the data are ignored (PCL pads files).
/// \throws ParseError naming the header line, or the point index in binary data.
ScanCloud read_pcd(std::string_view data, const std::filesystem::path& source,
                   const ReadOptions& options = {}, Diagnostics* diagnostics = nullptr,
                   std::optional<Viewpoint>* viewpoint = nullptr);

/// Writes binary by default (ascii on request). A cloud with more than one line is written
/// organized (WIDTH = the longest line or max sample_index + 1, HEIGHT = lines, NaN for missing
/// samples); colors as packed rgb.
void write_pcd(const ScanCloud& cloud, AtomicWriter& out, const WriteOptions& options = {});

} // namespace colorsurf::io
