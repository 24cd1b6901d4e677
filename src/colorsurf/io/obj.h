// SPDX-License-Identifier: MIT
// Wavefront OBJ: vertices with colors (`v x y z r g b`), normals and polygon faces (SPEC §1).
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/options.h"

#include <filesystem>
#include <span>
#include <string_view>

namespace colorsurf::io
{

/// Parses an OBJ file (SPEC §1). Reads `v x y z [w]` and the common color extension
/// `v x y z r g b [a]` (w and a are ignored), `vn`, and `f` with `v`, `v/vt`, `v//vn` or
/// `v/vt/vn` corners, 1-based or negative (relative) indices; polygons are fanned into
/// triangles. A vertex takes the normal of the first face corner that names it; without face
/// normals, `vn` records pair with `v` records by number when there are as many. Colors are 0..1
/// unless a value exceeds 1, then 0..255 (decided once per file). This differs from the ASC rule
/// on purpose: OBJ colors are 0..1 by convention, so a file holding only 0 and 1 is saturated
/// colors, not near-black ones. Colors are dropped with a warning when only some vertices have
/// one. vt, vp, g, o, s, usemtl, mtllib, l, p and comments are skipped silently; other keywords
/// are skipped with one warning. Coordinates beyond kShiftThreshold set ScanCloud::origin.
/// \throws ParseError "path:line: ..." on a malformed record (lenient: skipped and counted).
Geometry read_obj(std::string_view data, const std::filesystem::path& source,
                  const ReadOptions& options = {}, Diagnostics* diagnostics = nullptr);

/// Writes `v x y z r g b` (world coordinates in double when the cloud has an origin; colors as
/// 0..1 floats with enough digits that 8-bit values read back exactly), `vn` when there are
/// normals, and `f a b c` (`f a//a b//b c//c` with normals). Scan lines and intensity are not
/// stored.
void write_obj(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
               const WriteOptions& options = {});

} // namespace colorsurf::io
