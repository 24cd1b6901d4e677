// SPDX-License-Identifier: MIT
// ASC (scan lines) and its line-structure-free cousins XYZ and CSV (SPEC §1, thesis 5.3.1).
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/options.h"

#include <filesystem>
#include <string_view>

namespace colorsurf::io
{

/// Text point formats differ only in line markers and separators.
enum class TextLayout
{
    Asc, ///< space separated, Sendscan<N> after each line, **end cloud** at the end
    Xyz, ///< space separated, no markers (lines are lost)
    Csv, ///< comma separated with a header row, no markers
};

/// Parses ASC/XYZ/CSV text (SPEC §1). Columns per point, fixed for the whole file by its first
/// point: 3 (x y z), 4 (x y z intensity), 6 (x y z r g b) or 7 (x y z intensity r g b, as PTX).
/// Colors are 0..255 or 0..1, decided once per file. `Sendscan<N>` (any case, optional space)
/// ends a scan line; `**end cloud**` ends the data. Blank lines and `#` comments are skipped, and
/// so is one leading row without numbers (a CSV header).
/// \throws ParseError "source:line: expected ..." for a bad line (skipped and counted when
/// options.lenient).
ScanCloud read_asc(std::string_view text, const std::filesystem::path& source,
                   const ReadOptions& options = {}, Diagnostics* diagnostics = nullptr);

/// Writes `cloud` as text in `layout`. Coordinates are the shortest text that reads back exactly
/// (origin added in double); colors 0..255 integers; intensity when present.
void write_asc(const ScanCloud& cloud, AtomicWriter& out, TextLayout layout,
               const WriteOptions& options = {});

} // namespace colorsurf::io
