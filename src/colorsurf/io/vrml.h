// SPDX-License-Identifier: MIT
// VRML97 (.wrl): IndexedFaceSet / PointSet with per-vertex Color (SPEC §1, 5.3).
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/options.h"

#include <filesystem>
#include <span>
#include <string_view>

namespace colorsurf::io
{

/// Parses a VRML97 file (SPEC §1): a tolerant reader of the node syntax that collects every
/// IndexedFaceSet (coord Coordinate point, coordIndex polygons fanned into triangles, color Color
/// per vertex or, with colorPerVertex FALSE, per face, colorIndex, normal Normal when per vertex
/// and unindexed) and PointSet (coord, color), concatenated in file order. Other nodes and
/// fields, PROTO / EXTERNPROTO declarations, ROUTEs and comments are skipped; DEF names are
/// skipped and USE references ignored. Transforms are not applied. When some shapes have colors
/// and others not, the uncolored vertices are white (VRML's default without a material).
/// Coordinates beyond kShiftThreshold set ScanCloud::origin.
/// \throws ParseError "path:line: ..." on a syntax error or a bad index (lenient: bad faces and
/// vertices are skipped and counted; syntax errors are always fatal).
Geometry read_vrml(std::string_view data, const std::filesystem::path& source,
                   const ReadOptions& options = {}, Diagnostics* diagnostics = nullptr);

/// Writes `#VRML V2.0 utf8` with one Shape: an IndexedFaceSet (solid FALSE, colorPerVertex TRUE,
/// Coordinate, Color in 0..1 with enough digits to restore 8-bit values, Normal when present)
/// or, without faces, a PointSet. World coordinates are written in double when the cloud has an
/// origin.
void write_vrml(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
                const WriteOptions& options = {});

} // namespace colorsurf::io
