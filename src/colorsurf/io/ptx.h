// SPDX-License-Identifier: MIT
// PTX (Leica Cyclone export): one or more organized scans (SPEC §1).
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/options.h"

#include <filesystem>
#include <string_view>

namespace colorsurf::io
{

/// Parses PTX text: per scan a header (columns, rows, scanner position, 3 axis rows, 4x4
/// transform, row-vector convention: p' = [x y z 1]·M) followed by columns × rows points
/// `x y z i [r g b]`, column by column. Each column becomes one scan line; a point at exactly
/// (0, 0, 0) is a missing sample and is dropped, its row index kept in ScanCloud::sample_index.
/// The transform is applied; intensity is kept; scans follow one another.
/// \throws ParseError "source:line: ..." on a malformed header or point.
ScanCloud read_ptx(std::string_view text, const std::filesystem::path& source,
                   const ReadOptions& options = {}, Diagnostics* diagnostics = nullptr);

/// Writes one scan: each scan line is a column, rows = the longest line (or max sample_index+1),
/// missing samples as "0 0 0 0" points, identity transform, coordinates in world frame.
void write_ptx(const ScanCloud& cloud, AtomicWriter& out, const WriteOptions& options = {});

} // namespace colorsurf::io
