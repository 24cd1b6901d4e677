// SPDX-License-Identifier: MIT
// HalfEdgeMesh: index-based half-edge connectivity over a triangle mesh (SPEC §7, thesis 4.2.2):
// what mesh checks walk (boundary loops, fans, orientation). The decimator and the subdivider
// work on plain arrays of their own (mesh/decimate.cpp, mesh/subdivide.cpp).
#pragma once

#include "colorsurf/core/tri_mesh.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace colorsurf
{

inline constexpr std::uint32_t kNoIndex = 0xffffffffu; ///< "none": boundary face, no half-edge

/// Triangle mesh connectivity as half-edges, all links stored as indices (no pointers), plus
/// the vertex channels.
///
/// Half-edge h runs from `from(h)` to `to[h]` inside face `face[h]` (kNoIndex on a boundary);
/// `next`/`prev` go around that face (or boundary loop) counter-clockwise, `opposite[h]` is the
/// twin. A vertex's `vertex_halfedge` is one outgoing half-edge, the boundary one when the
/// vertex lies on a boundary (so is_boundary_vertex() is O(1)); kNoIndex for an isolated
/// vertex.
struct HalfEdgeMesh
{
    // Half-edges.
    std::vector<std::uint32_t> to;
    std::vector<std::uint32_t> next;
    std::vector<std::uint32_t> prev;
    std::vector<std::uint32_t> opposite;
    std::vector<std::uint32_t> face;
    // Faces.
    std::vector<std::uint32_t> face_halfedge;
    // Vertices and their channels (visit_channels in tri_mesh.h lists them; colors, normals,
    // intensity empty or one per vertex).
    std::vector<std::uint32_t> vertex_halfedge;
    std::vector<Vec3f> positions;
    std::vector<Rgb8> colors;
    std::vector<Vec3f> normals;
    std::vector<float> intensity;
    std::vector<std::uint8_t> flags; ///< one per vertex: the TriMesh's, or 0 (free for
                                     ///< algorithms: feature, locked, ...)
    Vec3d origin = Vec3d::Zero();

    std::size_t vertex_count() const { return positions.size(); }
    std::size_t face_count() const { return face_halfedge.size(); }
    std::size_t halfedge_count() const { return to.size(); }

    std::uint32_t from(std::uint32_t h) const { return to[opposite[h]]; }
    bool is_boundary(std::uint32_t h) const { return face[h] == kNoIndex; }
    bool is_boundary_edge(std::uint32_t h) const
    {
        return is_boundary(h) || is_boundary(opposite[h]);
    }
    bool is_isolated(std::uint32_t v) const { return vertex_halfedge[v] == kNoIndex; }
    bool is_boundary_vertex(std::uint32_t v) const
    {
        return !is_isolated(v) && is_boundary(vertex_halfedge[v]);
    }
    /// The next outgoing half-edge of from(h) counter-clockwise around it.
    std::uint32_t rotate_ccw(std::uint32_t h) const { return opposite[prev[h]]; }
    /// The next outgoing half-edge of from(h) clockwise around it.
    std::uint32_t rotate_cw(std::uint32_t h) const { return next[opposite[h]]; }

    /// Calls fn(h) for each outgoing half-edge of v, in O(valence).
    template <class Fn>
    void for_each_outgoing(std::uint32_t v, Fn&& fn) const
    {
        const std::uint32_t start = vertex_halfedge[v];
        if (start == kNoIndex)
            return;
        std::uint32_t h = start;
        do
        {
            fn(h);
            h = rotate_cw(h);
        } while (h != start);
    }
    /// Calls fn(w) for each neighbour w of v (its one-ring), in O(valence).
    template <class Fn>
    void for_each_neighbor(std::uint32_t v, Fn&& fn) const
    {
        for_each_outgoing(v, [&](std::uint32_t h) { fn(to[h]); });
    }
    /// Calls fn(f) for each face around v, in O(valence).
    template <class Fn>
    void for_each_face(std::uint32_t v, Fn&& fn) const
    {
        for_each_outgoing(v,
                          [&](std::uint32_t h)
                          {
                              if (face[h] != kNoIndex)
                                  fn(face[h]);
                          });
    }
    std::size_t valence(std::uint32_t v) const;
    /// The three vertices of face f, counter-clockwise.
    std::array<std::uint32_t, 3> face_vertices(std::uint32_t f) const
    {
        const std::uint32_t h = face_halfedge[f];
        return {to[prev[h]], to[h], to[next[h]]};
    }
    /// The half-edge from a to b, or kNoIndex; O(valence of a).
    std::uint32_t find_halfedge(std::uint32_t a, std::uint32_t b) const;
};

/// What building a HalfEdgeMesh had to repair. Every count is also a reason not to trust the
/// input as a clean manifold; none of them stops the build.
struct HalfEdgeBuildStats
{
    std::size_t degenerate_faces = 0;        ///< a repeated vertex index: skipped
    std::size_t non_manifold_edge_faces = 0; ///< would be the 3rd+ face on an edge: skipped
    std::size_t inconsistent_faces = 0;      ///< orientation opposite to a neighbour: skipped
    std::size_t non_manifold_vertices = 0;   ///< vertices whose faces form several fans
    std::size_t duplicated_vertices = 0;     ///< copies made so that each fan has its own vertex
    std::size_t skipped_faces() const
    {
        return degenerate_faces + non_manifold_edge_faces + inconsistent_faces;
    }
};

/// \brief Builds the half-edge connectivity of a triangle mesh in O(n) (SPEC §7).
/// \details Faces are added in order. A face is skipped (and counted) when it repeats a vertex,
/// or when one of its directed edges is already used by an earlier face: if the reverse edge is
/// used too the edge would get a third face (non-manifold edge), else the two faces disagree on
/// orientation. A vertex whose faces form several fans (a "bow tie") is split into one vertex
/// per fan, every channel copied. Face f of the result is the f-th face not skipped; vertex v
/// < mesh.vertex_count() is input vertex v.
/// \throws InvalidInput when `mesh` does not validate().
[[nodiscard]] HalfEdgeMesh build_half_edge_mesh(const TriMesh& mesh,
                                                HalfEdgeBuildStats* stats = nullptr);

/// The faces and vertices as a TriMesh (a bow tie's copies stay separate vertices).
[[nodiscard]] TriMesh to_tri_mesh(const HalfEdgeMesh& mesh);

/// Checks every link invariant (next/prev inverse, opposite an involution with swapped ends,
/// triangles of three half-edges with one face, boundary loops closed, vertex half-edges
/// outgoing and boundary ones preferred). Returns an empty string when all hold, else the
/// first violation. For tests and assertions; O(n).
[[nodiscard]] std::string check_invariants(const HalfEdgeMesh& mesh);

/// Number of boundary loops (holes and outer borders) of the live mesh.
std::size_t count_boundary_loops(const HalfEdgeMesh& mesh);

} // namespace colorsurf
