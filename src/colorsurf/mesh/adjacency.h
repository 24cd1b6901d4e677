// SPDX-License-Identifier: MIT
// The vertex adjacency of a triangle mesh as one CSR table, built once per call of a mesh
// algorithm (smoothing, subdivision): each vertex's neighbours, sorted, with the opposite
// corners of the faces on each edge (for cotangent weights) and the kind of every vertex.
#pragma once

#include "colorsurf/core/tri_mesh.h"

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace colorsurf::mesh
{

enum class VertexKind : std::uint8_t
{
    Interior,    ///< every edge has two faces
    Boundary,    ///< two edges with one face (an ordinary open border)
    NonManifold, ///< an edge with more than two faces, more than two border edges, or faces in
                 ///< more than one fan around it (two cones touching at their tips)
    Isolated,    ///< in no (non-degenerate) face
};

struct VertexAdjacency
{
    static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

    std::vector<std::uint32_t> offsets;   ///< vertex_count + 1 offsets into neighbors
    std::vector<std::uint32_t> neighbors; ///< per vertex, sorted, each once
    /// Two per neighbour slot: the third corners of the faces on edge (vertex, neighbour);
    /// kNone where the edge has fewer faces (a border edge has one).
    std::vector<std::uint32_t> opposite;
    std::vector<std::uint8_t> faces_on_edge; ///< per slot: 1 border, 2 interior, >2 non-manifold
    std::vector<VertexKind> kind;            ///< per vertex
    std::size_t degenerate_faces = 0;        ///< faces repeating a vertex, left out of the table

    std::size_t vertex_count() const { return kind.size(); }
    std::span<const std::uint32_t> neighbors_of(std::size_t v) const
    {
        return {neighbors.data() + offsets[v], offsets[v + 1] - offsets[v]};
    }
};

/// Builds the table in O(faces): a counting pass, a fill, and a sort of each vertex's few
/// entries (parallel over vertices). Faces must index below vertex_count.
[[nodiscard]] VertexAdjacency build_adjacency(std::span<const Face> faces,
                                              std::size_t vertex_count);

} // namespace colorsurf::mesh
