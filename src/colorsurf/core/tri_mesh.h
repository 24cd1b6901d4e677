// SPDX-License-Identifier: MIT
// TriMesh: an indexed triangle mesh with per-vertex channels (plain data).
#pragma once

#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/types.h"

#include <array>
#include <concepts>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace colorsurf
{

using Face = std::array<std::uint32_t, 3>; ///< counter-clockwise seen from outside

/// An indexed triangle mesh. Vertex channels are empty or hold one value per vertex;
/// world position = origin + positions[i] (see ScanCloud::origin).
struct TriMesh
{
    std::vector<Vec3f> positions;
    std::vector<Rgb8> colors;        ///< empty = no color
    std::vector<Vec3f> normals;      ///< optional, per vertex
    std::vector<float> intensity;    ///< optional, as the scanner reported it
    std::vector<std::uint8_t> flags; ///< optional bits per vertex (vertex_flag)
    std::vector<Face> faces;
    Vec3d origin = Vec3d::Zero();

    std::size_t vertex_count() const { return positions.size(); }
    std::size_t face_count() const { return faces.size(); }
    bool has_colors() const { return !colors.empty(); }
    bool has_normals() const { return !normals.empty(); }
    bool has_intensity() const { return !intensity.empty(); }
    bool has_flags() const { return !flags.empty(); }
};

struct HalfEdgeMesh;

/// The vertex channels of meshes c, more... (core/channels.h), the one list of them for both
/// mesh kinds: a TriMesh and a HalfEdgeMesh hold the same channels.
template <class F, class C, class... More>
requires std::same_as<std::remove_const_t<C>, TriMesh> ||
    std::same_as<std::remove_const_t<C>, HalfEdgeMesh>
void visit_channels(F&& f, C& c, More&... more)
{
    f(channel::position, c.positions, more.positions...);
    f(channel::color, c.colors, more.colors...);
    f(channel::normal, c.normals, more.normals...);
    f(channel::intensity, c.intensity, more.intensity...);
    f(channel::flags, c.flags, more.flags...);
}

/// Checks channel sizes, finite positions and face indices in range.
/// \throws InvalidInput naming the first broken invariant.
void validate(const TriMesh& mesh);

/// A mesh over the points of a cloud: vertex i is point i with every channel a mesh holds
/// (color, normal, intensity, flags) and the cloud's origin; lines and sample indices stay with
/// the cloud.
[[nodiscard]] TriMesh to_tri_mesh(const ScanCloud& points, std::vector<Face> faces);

/// The vertices of a mesh as a cloud of one line, with every channel a cloud holds (for
/// writers, which take points + faces).
[[nodiscard]] ScanCloud to_scan_cloud(const TriMesh& mesh);

} // namespace colorsurf
