// SPDX-License-Identifier: MIT
// Reading and writing scans and meshes, the format chosen by file extension (SPEC §1).
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/io/options.h"

#include <filesystem>
#include <span>
#include <string_view>

namespace colorsurf::io
{

enum class Format
{
    Asc,  ///< .asc: scan lines ended by Sendscan<N>, **end cloud**
    Xyz,  ///< .xyz .xyzrgb .txt .pts: one point per line, no line structure
    Csv,  ///< .csv: comma separated, optional header row
    Ply,  ///< .ply: ascii or binary, colors, faces, scan_line property
    Ptx,  ///< .ptx: Leica, one or more organized scans
    Pcd,  ///< .pcd: PCL, ascii/binary/binary_compressed, organized or not
    Obj,  ///< .obj: Wavefront, `v x y z r g b` colors, polygon faces
    Stl,  ///< .stl: ascii or binary triangles, VisCAM/SolidView 15-bit face colors
    Off,  ///< .off: OFF / COFF, per-vertex colors, polygon faces
    Vrml, ///< .wrl: VRML97 IndexedFaceSet / PointSet with per-vertex Color
    Gltf, ///< .gltf: glTF 2.0 JSON with an embedded buffer
    Glb,  ///< .glb: glTF 2.0 binary container
};

std::string_view to_string(Format format);
/// The format for a path's extension (any case).
/// \throws InvalidInput naming the extension and the supported ones.
Format format_of(const std::filesystem::path& path);
/// True for formats that store triangles.
bool has_faces(Format format);

/// Reads any supported file. Faces are empty for point formats.
/// \throws IoError (cannot read), ParseError (malformed, "path:line: ..."), InvalidInput
/// (extension).
Geometry read(const std::filesystem::path& path, const ReadOptions& options = {},
              Diagnostics* diagnostics = nullptr);
/// read() for a scan: faces, if the file has any, are dropped with a warning.
ScanCloud read_scan(const std::filesystem::path& path, const ReadOptions& options = {},
                    Diagnostics* diagnostics = nullptr);

/// Writes atomically (temp file + rename). Faces go to formats that store them; writing faces
/// to a point format drops them with a warning.
/// \throws IoError, InvalidInput (extension, invalid geometry).
void write(const ScanCloud& points, std::span<const Face> faces, const std::filesystem::path& path,
           const WriteOptions& options = {}, Diagnostics* diagnostics = nullptr);
inline void write_scan(const ScanCloud& cloud, const std::filesystem::path& path,
                       const WriteOptions& options = {}, Diagnostics* diagnostics = nullptr)
{
    write(cloud, {}, path, options, diagnostics);
}

} // namespace colorsurf::io
