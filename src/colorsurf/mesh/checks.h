// SPDX-License-Identifier: MIT
// What a mesh is made of and what is wrong with it: counts for `colorsurf info` and reports.
#pragma once

#include "colorsurf/core/tri_mesh.h"

#include <cstddef>

namespace colorsurf::mesh
{

struct MeshStats
{
    std::size_t vertices = 0;
    std::size_t faces = 0;
    std::size_t edges = 0;                 ///< undirected
    std::size_t boundary_edges = 0;        ///< with one face
    std::size_t boundary_loops = 0;        ///< holes and outer borders (of the manifold part)
    std::size_t non_manifold_edges = 0;    ///< with three or more faces
    std::size_t inconsistent_edges = 0;    ///< two faces that run the edge the same way
    std::size_t non_manifold_vertices = 0; ///< faces around it form several fans
    std::size_t degenerate_faces = 0;      ///< a repeated vertex or zero area
    std::size_t isolated_vertices = 0;     ///< in no face
    std::size_t components = 0;            ///< face-connected pieces
    double edge_min = 0.0;                 ///< edge lengths (scan units); 0 without edges
    double edge_mean = 0.0;
    double edge_max = 0.0;
    double area = 0.0;

    /// True when nothing above says the mesh is broken (holes and loose vertices are fine).
    bool is_clean_manifold() const
    {
        return non_manifold_edges == 0 && inconsistent_edges == 0 && non_manifold_vertices == 0 &&
               degenerate_faces == 0;
    }
};

/// Counts the mesh's elements and defects in O(n log n); never throws on a broken mesh
/// (only on one whose face indices are out of range: validate()).
[[nodiscard]] MeshStats mesh_stats(const TriMesh& mesh);

/// Two faces on an edge whose normals are more than this far apart fold the surface back on
/// itself (a dihedral angle under 60 degrees): a scanned surface hardly ever does, a mesh
/// stitched over points that are no scan grid does at every other edge.
inline constexpr double kFoldAngleDeg = 120.0;

struct FoldStats
{
    std::size_t interior_edges = 0; ///< edges with exactly two faces (not degenerate)
    std::size_t folded_edges = 0;   ///< of which the faces' normals are > kFoldAngleDeg apart
    double share() const
    {
        return interior_edges ? double(folded_edges) / double(interior_edges) : 0.0;
    }
};

/// Counts the folded interior edges in O(n), from the faces' geometry alone (the angle is the
/// same whichever way the two faces are wound). Degenerate faces and non-manifold edges are
/// left out.
[[nodiscard]] FoldStats count_folds(const TriMesh& mesh);

} // namespace colorsurf::mesh
