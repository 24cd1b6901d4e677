// SPDX-License-Identifier: MIT
// glTF 2.0: .gltf (JSON, embedded or external buffers) and .glb (binary container) (SPEC §1).
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/options.h"

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace colorsurf::io
{

/// Parses glTF 2.0 JSON or GLB (recognised by its magic, whatever the extension) (SPEC §1).
/// Buffers come from base64 data URIs, the GLB BIN chunk, or relative files beside `source`
/// (other URI schemes and absolute paths are refused, so a file cannot make the reader open an
/// arbitrary path). Every mesh instance of the default scene is read (all meshes once when the
/// file has no nodes) with its node's transform applied in double (the glTF node hierarchy:
/// matrix or translation/rotation/scale); when the first instance's translation is large it
/// becomes ScanCloud::origin, so write_gltf's origin comes back exactly. Primitives of mode 4
/// (triangles), 5 (strip), 6 (fan) and 0 (points) are concatenated; line primitives are
/// skipped with a warning. Attributes read: POSITION, NORMAL, COLOR_0 (float, normalized ubyte
/// or ushort, VEC3 or VEC4; glTF colors are linear and converted to 8-bit sRGB); indices of
/// ubyte, ushort or uint. Materials and textures are ignored; primitives without COLOR_0 are
/// white when others have colors. Sparse accessors and compressed meshes (Draco, meshopt) are
/// refused. Every offset and length is checked against its buffer.
/// \throws ParseError: "path: accessor 3: ..." (JSON structure, binary data), "path:line: ..."
/// (malformed JSON); IoError when an external buffer file cannot be read. Lenient: triangles
/// with an out-of-range index and non-finite vertices are skipped and counted.
Geometry read_gltf(std::string_view data, const std::filesystem::path& source,
                   const ReadOptions& options = {}, Diagnostics* diagnostics = nullptr);

/// Writes glTF 2.0 JSON with the buffer embedded as a base64 data URI: one node, one mesh, one
/// primitive with POSITION (float VEC3 with min/max), COLOR_0 (normalized ushort VEC4, linear,
/// so 8-bit sRGB colors read back exactly), NORMAL when present, and uint32 indices (mode 4), or
/// mode 0 (points) without faces. Positions are the cloud's float local coordinates and the
/// node's translation is ScanCloud::origin, so survey coordinates keep their precision. An
/// empty cloud gives a file with an asset only.
void write_gltf(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
                const WriteOptions& options = {});

/// write_gltf() as GLB: 12-byte header, the JSON chunk padded with spaces, the BIN chunk.
void write_glb(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
               const WriteOptions& options = {});

/// One mesh of a file holding several, and its node's name.
struct GltfMesh
{
    const ScanCloud& points;
    std::span<const Face> faces;
    std::string name;
};

/// Several meshes in one file (glTF / GLB), one node each, sharing one buffer and material: the
/// levels of detail of one model, finest first. With more than one, the scene shows the first
/// node, whose MSFT_lod extension lists the others (a viewer without it shows the first; our
/// reader reads the first). Empty meshes are left out.
void write_gltf(std::span<const GltfMesh> meshes, AtomicWriter& out,
                const WriteOptions& options = {});
void write_glb(std::span<const GltfMesh> meshes, AtomicWriter& out,
               const WriteOptions& options = {});

} // namespace colorsurf::io
