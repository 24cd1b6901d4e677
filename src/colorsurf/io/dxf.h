// SPDX-License-Identifier: MIT
// DXF (.dxf): AutoCAD R2000 ASCII drawings of points, meshes, curves and surfaces (SPEC §1,
// thesis 5.3.4). colorsurf writes DXF; it does not read it.
#pragma once

#include "colorsurf/core/types.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/options.h"

#include <cstdint>

namespace colorsurf::io
{

/// Writes an ASCII DXF R2000 (AC1015) drawing (docs/FORMATS.md): the HEADER, CLASSES, TABLES,
/// BLOCKS and OBJECTS that R2000 readers require, and in ENTITIES, each on its own layer:
/// - POINTS: without faces, each point as a POINT;
/// - MESH: each triangle as a 3DFACE (its fourth corner = its third);
/// - CURVES: each curve as a SPLINE (degree, knots, control points, weights when rational);
/// - SURFACES: each surface tessellated into 3DFACE quads on a grid of parameters.
/// A colored entity has the nearest AutoCAD color index (group 62) and its exact color (group
/// 420, 0x00RRGGBB); a face takes the mean of its corners' colors. Uncolored entities are BYLAYER.
/// Units: millimetres ($INSUNITS 4).
/// \throws InvalidInput for an invalid curve or surface or a non-finite coordinate, before
/// anything is written; IoError from the writer.
void write_dxf(const GeometryView& geometry, AtomicWriter& out, const WriteOptions& options = {});

/// The AutoCAD color index (1..255) nearest to a color (squared RGB distance; the palette
/// ezdxf and AutoCAD use by default).
int nearest_aci(const Rgb8& color);

} // namespace colorsurf::io
