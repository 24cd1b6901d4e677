// SPDX-License-Identifier: MIT
// Crack zipping, decimation's pre-pass (mesh/decimate.h, DecimateParams::pair_distance):
// Garland–Heckbert's virtual pairs in the one form that keeps the mesh a manifold. One of
// decimate()'s phases, namespace qem; not an API of its own.
#pragma once

#include "colorsurf/core/tri_mesh.h"
#include "colorsurf/mesh/fans.h"

#include <cstdint>
#include <vector>

namespace colorsurf::mesh::qem
{

/// \brief Zips cracks narrower than `distance` from their tips.
/// \details Where border vertex a has its two border neighbours within `distance` of each
/// other, sharing no neighbour but a and no edge, they merge at their midpoint (the mean color,
/// the union of their color-boundary flags): the border edges on either side of a become one
/// inner edge, and the merged vertex is the tip of what is left of the crack. The nearest pairs
/// first. No face turns by more than acos(kMinCos). Locked vertices take no part.
/// \return The vertices merged away (their faces are the merged vertex's now); `mesh`'s
/// positions, colors and flags, `fans` and `border` follow.
std::vector<std::uint32_t> zip_cracks(TriMesh& mesh, Fans& fans,
                                      const std::vector<std::uint8_t>& locked,
                                      std::vector<std::uint8_t>& border, double distance);

} // namespace colorsurf::mesh::qem
