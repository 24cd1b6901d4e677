// SPDX-License-Identifier: MIT
// TriMesh: an indexed triangle mesh with per-vertex channels (plain data).
#pragma once

#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/types.h"

#include <array>
#include <cstdint>
#include <vector>

namespace colorsurf
{

using Face = std::array<std::uint32_t, 3>; ///< counter-clockwise seen from outside

/// An indexed triangle mesh. Vertex channels are empty or hold one value per vertex;
/// world position = origin + positions[i] (see ScanCloud::origin).
struct TriMesh
{
    std::vector<Vec3f> positions;
    std::vector<Rgb8> colors;   ///< empty = no color
    std::vector<Vec3f> normals; ///< optional, per vertex
    std::vector<Face> faces;
    Vec3d origin = Vec3d::Zero();

    std::size_t vertex_count() const { return positions.size(); }
    std::size_t face_count() const { return faces.size(); }
    bool has_colors() const { return !colors.empty(); }
    bool has_normals() const { return !normals.empty(); }
};

/// Checks channel sizes, finite positions and face indices in range.
/// \throws InvalidInput naming the first broken invariant.
void validate(const TriMesh& mesh);

/// A mesh over the points of a cloud: vertex i is point i with its color, normal and the
/// cloud's origin (intensity, lines and sample indices stay with the cloud).
[[nodiscard]] TriMesh to_tri_mesh(const ScanCloud& points, std::vector<Face> faces);

/// The vertices of a mesh as a cloud of one line (for writers, which take points + faces).
[[nodiscard]] ScanCloud to_scan_cloud(const TriMesh& mesh);

} // namespace colorsurf
