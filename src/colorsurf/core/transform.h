// SPDX-License-Identifier: MIT
// Moving a scan as a whole: a 4x4 affine matrix applied to every point (and normal), a pose made
// from a translation and a quaternion, and several scans merged into one, each keeping its lines.
#pragma once

#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/tri_mesh.h"
#include "colorsurf/core/types.h"

#include <Eigen/Geometry>
#include <span>
#include <string>
#include <vector>

namespace colorsurf
{

/// The matrix that rotates by `rotation` (normalized first), then translates by `translation`:
/// world' = R·world + t.
Mat4d pose_matrix(const Vec3d& translation, const Eigen::Quaterniond& rotation);

/// True when `m` is a rigid motion (a rotation and a translation, last row 0 0 0 1) within
/// `tolerance` on each entry of RᵀR − I and on det R − 1.
bool is_rigid(const Mat4d& m, double tolerance = 1e-6);

/// Checks that `m` is an affine map a cloud can be moved by: every entry finite, last row
/// 0 0 0 1, the 3x3 part invertible. \throws InvalidParameter naming `what` otherwise.
void check_affine(const Mat4d& m, std::string_view what);

/// Moves every point of `cloud` by the affine map `m` (world' = A·world + t): the origin is
/// mapped and the positions relative to it take the linear part only, so large coordinates keep
/// their float precision. Normals go by the inverse transpose and are made unit length again.
/// Lines, colors and every other channel stay as they are. \throws InvalidParameter when `m`
/// is not affine (check_affine).
void transform_cloud(ScanCloud& cloud, const Mat4d& m);
/// The same for a mesh's vertices; a mirror (negative determinant) also turns every face's
/// winding, so the faces still face out.
void transform_mesh(TriMesh& mesh, const Mat4d& m);

/// What merge_clouds() did not carry: the channels some inputs lacked.
struct MergeStats
{
    std::vector<std::string> dropped_channels; ///< e.g. "normals": held by some inputs only
};

/// The clouds one after the other, each keeping its scan lines (line k of cloud j is a line of
/// the result), in the first cloud's origin. A channel is kept when every input has it, and
/// dropped (named in MergeStats) otherwise. The mode is kept when every input shares it, except
/// Rotating (its last line would neighbour another scan's first): Unknown then.
/// \throws TooLarge when the points together exceed kMaxCloudPoints.
ScanCloud merge_clouds(std::span<const ScanCloud> clouds, MergeStats* stats = nullptr);

} // namespace colorsurf
