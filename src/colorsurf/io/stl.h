// SPDX-License-Identifier: MIT
// STL: ascii and binary triangle soups, with VisCAM/SolidView 15-bit face colors (SPEC §1, 5.3.2).
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/options.h"

#include <filesystem>
#include <span>
#include <string_view>

namespace colorsurf::io
{

/// Parses an ascii or binary STL file (SPEC §1). Binary is recognised by its size
/// (84 + 50 * count bytes, which also settles binary files whose header starts with "solid") or
/// by control bytes near the start; anything else starting with "solid" is ascii. Vertices with
/// bitwise-equal coordinates are merged (-0 equals +0), so the mesh comes back indexed and
/// connected. Binary face colors are read when faces mark them valid: VisCAM/SolidView (bit 15
/// set, blue in bits 0-4, green 5-9, red 10-14) or, when the header holds "COLOR=", Materialise
/// Magics (red in the low bits, bit 15 clear = own color, set = the header's object color). A
/// vertex takes the color of the first colored face using it; vertices of uncolored faces only are
/// white. A header "colorsurf origin x y z" (written by write_stl) restores ScanCloud::origin.
/// Facet normals are not kept. \throws ParseError: ascii "path:line: ...", binary "path:
/// triangle k: ..." (lenient: bad facets are skipped and counted).
Geometry read_stl(std::string_view data, const std::filesystem::path& source,
                  const ReadOptions& options = {}, Diagnostics* diagnostics = nullptr);

/// Writes binary STL by default (options.encoding == Ascii: ascii). Facet normals are computed
/// from the vertices (unit, or 0 0 0 for a degenerate face). STL has no standard color: binary
/// files carry the VisCAM/SolidView 15-bit color in each attribute word (bit 15 set = valid, red
/// bits 10-14, green 5-9, blue 0-4), the face color being the mean of its vertex colors rounded to
/// the nearest of 32 levels per channel (so at most 4 off per 8-bit channel); ascii files carry
/// none. Binary STL is float only, so a cloud with an origin is written relative to its rounded
/// origin, named in the header as "colorsurf origin x y z"; ascii writes world coordinates in
/// double. Points not used by a face, per-vertex normals and scan lines are not stored.
void write_stl(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
               const WriteOptions& options = {});

} // namespace colorsurf::io
