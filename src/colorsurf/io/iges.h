// SPDX-License-Identifier: MIT
// IGES 5.3 (.igs .iges): points, meshes, B-spline curves and surfaces for CAD (SPEC §1, thesis
// 5.3.3). colorsurf writes IGES; it does not read it.
#pragma once

#include "colorsurf/io/file.h"
#include "colorsurf/io/options.h"

#include <cstddef>

namespace colorsurf::io
{

/// At most this many 314 color definitions in one file: more distinct colors are quantised to
/// fewer levels per channel (docs/FORMATS.md).
inline constexpr std::size_t kIgesMaxColors = 4096;

/// Writes an IGES 5.3 file of fixed 80-column records (Start, Global, Directory Entry,
/// Parameter Data, Terminate; docs/FORMATS.md says what each entity holds):
/// - without faces, each point as a 116 point;
/// - with faces, each triangle as a 128 bilinear B-spline patch (degree 1 x 1, its third corner
///   doubled), which OpenCASCADE reads as one face each;
/// - each curve as a 126 rational B-spline entity, a straight segment (degree 1, two control
///   points) as a 110 line; each surface as a 128 rational B-spline entity;
/// - each distinct color (point colors, face colors as the mean of their corners, curve and
///   surface colors) as one 314 color definition, pointed at from the D-entry color field.
/// Units are millimetres. The date is the current time, or SOURCE_DATE_EPOCH when that is set
/// (reproducible files). Numbers are written with the digits that read back to the same double.
/// \throws InvalidInput for an invalid curve or surface (validate()) or a non-finite coordinate,
/// before anything is written; IoError from the writer.
void write_iges(const GeometryView& geometry, AtomicWriter& out, const WriteOptions& options = {});

namespace detail
{
/// S(u, v) of a valid surface by de Boor's algorithm, u and v inside its domain: what the CAD
/// writers need to judge closedness (IGES) and to tessellate (DXF). io depends on core only, so
/// it cannot use fit::evaluate.
Vec3d surface_point(const BSplineSurface& surface, double u, double v);
} // namespace detail

} // namespace colorsurf::io
