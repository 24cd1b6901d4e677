// SPDX-License-Identifier: MIT
// PLY (Stanford polygon format): ascii and binary, colors, normals, faces, scan lines (SPEC §1).
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/options.h"

#include <filesystem>
#include <span>
#include <string_view>

namespace colorsurf::io
{

/// Parses a PLY file (ascii, binary_little_endian, binary_big_endian). Vertex properties read:
/// x y z (float or double); red green blue (uchar, ushort, or float 0..1; also diffuse_*);
/// nx ny nz; intensity / scalar_intensity; scan_line (the scan line of each point: points are
/// split into lines where it changes), scan_sample and line_break (any type, non-zero = 1).
/// Faces: vertex_indices / vertex_index lists, polygons fanned into triangles. Stanford range
/// scans (`element range_grid`, `obj_info num_cols` / `num_rows`, each cell listing 0 or 1
/// vertex) are read organized: one scan line per grid row holding a point, in column order,
/// the column as ScanCloud::sample_index; vertices in no cell are dropped (with a warning) and
/// faces renumbered. Other elements and properties are skipped.
/// \throws ParseError naming the line (ascii, header) or the element and index (binary).
Geometry read_ply(std::string_view data, const std::filesystem::path& source,
                  const ReadOptions& options = {}, Diagnostics* diagnostics = nullptr);

/// Writes binary little endian by default (options.encoding selects ascii or big endian).
/// Coordinates are float, or double when the cloud has a global shift; colors uchar; normals,
/// intensity, scan_line (when there is more than one line), scan_sample and uchar line_break
/// when present.
void write_ply(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
               const WriteOptions& options = {});

} // namespace colorsurf::io
