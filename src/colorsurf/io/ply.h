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
/// split into lines where it changes) and scan_sample. Faces: vertex_indices / vertex_index
/// lists, polygons fanned into triangles. Other elements and properties are skipped.
/// \throws ParseError naming the line (ascii, header) or the element and index (binary).
Geometry read_ply(std::string_view data, const std::filesystem::path& source,
                  const ReadOptions& options = {}, Diagnostics* diagnostics = nullptr);

/// Writes binary little endian by default (options.encoding selects ascii or big endian).
/// Coordinates are float, or double when the cloud has a global shift; colors uchar; normals,
/// intensity, scan_line (when there is more than one line) and scan_sample when present.
void write_ply(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
               const WriteOptions& options = {});

} // namespace colorsurf::io
