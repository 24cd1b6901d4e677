// SPDX-License-Identifier: MIT
// OFF (Object File Format, Geomview/Princeton): vertices with colors and polygon faces (SPEC §1).
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/options.h"

#include <filesystem>
#include <span>
#include <string_view>

namespace colorsurf::io
{

/// Parses an OFF file (SPEC §1): the keyword OFF, COFF, NOFF or CNOFF (the counts may follow on
/// the same line), "vertices faces edges", the vertices `x y z [nx ny nz] [r g b [a]]` and the
/// faces `n i0 ... i(n-1) [color]`, fanned into triangles; per-face colors are ignored. A plain
/// OFF vertex with 3 or 4 extra values carries a color too. Colors are ints 0..255 or floats
/// 0..1, decided once per file: 0..255 when a value exceeds 1 or no value is written with a
/// decimal point or exponent. `#` starts a comment. Coordinates beyond kShiftThreshold set
/// ScanCloud::origin.
/// \throws ParseError "path:line: ..." (lenient: bad vertices and faces are skipped and counted).
Geometry read_off(std::string_view data, const std::filesystem::path& source,
                  const ReadOptions& options = {}, Diagnostics* diagnostics = nullptr);

/// Writes OFF, or COFF when there are colors (`x y z r g b 255`, 8-bit ints), NOFF / CNOFF when
/// there are normals, with world coordinates in double when the cloud has an origin. Scan lines
/// and intensity are not stored.
void write_off(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
               const WriteOptions& options = {});

} // namespace colorsurf::io
