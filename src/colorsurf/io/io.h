// SPDX-License-Identifier: MIT
// Reading and writing scans and meshes, the format chosen by file extension (SPEC §1).
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/io/options.h"

#include <cstdint>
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
    Las,  ///< .las: ASPRS LAS 1.0-1.4, point formats 0-10 (LAZ refused)
    Iges, ///< .igs .iges: IGES 5.3 points, bilinear patches, B-spline curves and surfaces (write)
    Dxf,  ///< .dxf: AutoCAD R2000 ASCII: POINT, 3DFACE, SPLINE, layers and true colors (write)
};

class AtomicWriter;

/// One row of the format table: everything io knows about a format, in one place. A new
/// format is a reader/writer pair in its own file plus one row (docs/ARCHITECTURE.md).
struct FormatInfo
{
    Format format;
    std::string_view name;                        ///< as reports print it
    std::span<const std::string_view> extensions; ///< lower case, with the dot; first = main
    bool faces = false;                           ///< stores triangles
    bool curves = false;                          ///< stores B-spline curves
    bool surfaces = false;                        ///< stores B-spline surfaces
    bool lines = false;                           ///< keeps the scan-line structure
    bool text = false; ///< always text (never binary): a NUL byte means a wrong file
    /// Parses a whole file held in memory; nullptr for a format colorsurf only writes.
    Geometry (*read)(std::string_view data, const std::filesystem::path& source,
                     const ReadOptions& options, Diagnostics* diagnostics) = nullptr;
    /// Writes what the format can hold (the callers warn about the rest).
    void (*write)(const GeometryView& geometry, AtomicWriter& out,
                  const WriteOptions& options) = nullptr;
    /// The WriteOptions::encoding values the writer honours besides Default.
    enum class Encodings : std::uint8_t
    {
        One,            ///< the format has one encoding
        AsciiOrBinary,  ///< Ascii, BinaryLittleEndian
        AsciiOrEndians, ///< Ascii, BinaryLittleEndian, BinaryBigEndian
    } encodings = Encodings::One;
    /// Which points the writer writes.
    enum class Points : std::uint8_t
    {
        All,       ///< every point, with faces or not
        OfFaces,   ///< a mesh as its faces alone (a vertex no face uses is lost), points
                   ///< without faces as points (IGES, DXF)
        OnlyFaces, ///< triangles only: the vertices faces use, no point without faces (STL)
    } points = Points::All;
};

/// What a write put in the file.
struct WriteSummary
{
    std::size_t points = 0; ///< the points or vertices the file holds
    std::size_t faces = 0;
};

/// Every supported format, in the order of the Format enum.
std::span<const FormatInfo> formats();
const FormatInfo& format_info(Format format);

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
/// read() for a mesh: vertices with the channels a mesh holds (core/channels.h) and the faces;
/// a point file gives a mesh without faces.
TriMesh read_mesh(const std::filesystem::path& path, const ReadOptions& options = {},
                  Diagnostics* diagnostics = nullptr);

/// Writes atomically (temp file + rename). What the format cannot store (faces in a point
/// format, curves or surfaces outside a CAD format, vertices no face uses in a format that
/// writes a mesh as its faces: FormatInfo::points) is dropped with a warning.
/// \return what the file holds.
/// \throws IoError, InvalidInput (extension, invalid geometry).
WriteSummary write(const GeometryView& geometry, const std::filesystem::path& path,
                   const WriteOptions& options = {}, Diagnostics* diagnostics = nullptr);
inline WriteSummary write(const ScanCloud& points, std::span<const Face> faces,
                          const std::filesystem::path& path, const WriteOptions& options = {},
                          Diagnostics* diagnostics = nullptr)
{
    return write(GeometryView(points, faces), path, options, diagnostics);
}
inline void write_scan(const ScanCloud& cloud, const std::filesystem::path& path,
                       const WriteOptions& options = {}, Diagnostics* diagnostics = nullptr)
{
    write(GeometryView(cloud), path, options, diagnostics);
}
/// Writes a mesh with every channel it holds.
void write_mesh(const TriMesh& mesh, const std::filesystem::path& path,
                const WriteOptions& options = {}, Diagnostics* diagnostics = nullptr);

} // namespace colorsurf::io
