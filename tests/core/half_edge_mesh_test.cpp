// SPDX-License-Identifier: MIT
#include "colorsurf/core/half_edge_mesh.h"
#include "support/mesh_fixtures.h"

#include <algorithm>
#include <chrono>
#include <gtest/gtest.h>
#include <random>
#include <set>

namespace colorsurf
{
namespace
{

using test::grid_mesh;
using test::uv_sphere;

long euler(const HalfEdgeMesh& m)
{
    return long(m.vertex_count()) - long(m.halfedge_count() / 2) + long(m.face_count());
}

std::set<std::array<std::uint32_t, 3>> canonical(const std::vector<Face>& faces)
{
    std::set<std::array<std::uint32_t, 3>> out;
    for (Face f : faces)
    {
        std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
        out.insert(f);
    }
    return out;
}

TEST(HalfEdgeMesh, GridBuildsWithAllInvariants)
{
    const TriMesh grid = grid_mesh(5, 7);
    HalfEdgeBuildStats st;
    const HalfEdgeMesh m = build_half_edge_mesh(grid, &st);
    EXPECT_EQ(check_invariants(m), "");
    EXPECT_EQ(st.skipped_faces(), 0u);
    EXPECT_EQ(m.face_count(), grid.face_count());
    EXPECT_EQ(count_boundary_loops(m), 1u);
    EXPECT_EQ(euler(m), 1); // a disc
    for (std::uint32_t h = 0; h < m.halfedge_count(); ++h)
    {
        EXPECT_EQ(m.opposite[m.opposite[h]], h);
        if (!m.is_boundary(h))
        {
            EXPECT_EQ(m.next[m.next[m.next[h]]], h);
        }
        EXPECT_EQ(m.face[m.next[h]], m.face[h]);
    }
    // Interior vertex (row 2, col 3): valence 6, six faces; its one-ring is the grid neighbours
    // along the rows, the columns and the cells' diagonals.
    const std::uint32_t v = 2 * 7 + 3;
    EXPECT_EQ(m.valence(v), 6u);
    std::size_t faces = 0;
    m.for_each_face(v, [&](std::uint32_t) { ++faces; });
    EXPECT_EQ(faces, 6u);
    std::set<std::uint32_t> ring;
    m.for_each_neighbor(v, [&](std::uint32_t w) { ring.insert(w); });
    EXPECT_EQ(ring, (std::set<std::uint32_t>{v - 8, v - 7, v - 1, v + 1, v + 7, v + 8}));
    EXPECT_FALSE(m.is_boundary_vertex(v));
    EXPECT_TRUE(m.is_boundary_vertex(0));
    EXPECT_EQ(canonical(to_tri_mesh(m).faces), canonical(grid.faces));
}

TEST(HalfEdgeMesh, ClosedSphereHasNoBoundary)
{
    const HalfEdgeMesh m = build_half_edge_mesh(uv_sphere(8, 12));
    EXPECT_EQ(check_invariants(m), "");
    EXPECT_EQ(count_boundary_loops(m), 0u);
    EXPECT_EQ(euler(m), 2);
    for (std::uint32_t v = 0; v < m.vertex_count(); ++v)
        EXPECT_FALSE(m.is_boundary_vertex(v));
}

TEST(HalfEdgeMesh, ReportsNonManifoldEdgeAndKeepsInvariants)
{
    // Three triangles on the edge 0-1.
    TriMesh t;
    t.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    t.faces = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
    HalfEdgeBuildStats st;
    const HalfEdgeMesh m = build_half_edge_mesh(t, &st);
    EXPECT_EQ(st.non_manifold_edge_faces, 1u);
    EXPECT_EQ(m.face_count(), 2u);
    EXPECT_EQ(check_invariants(m), "");
}

TEST(HalfEdgeMesh, ReportsInconsistentOrientation)
{
    TriMesh t;
    t.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
    t.faces = {{0, 1, 2}, {0, 1, 3}}; // both run 0 -> 1
    HalfEdgeBuildStats st;
    const HalfEdgeMesh m = build_half_edge_mesh(t, &st);
    EXPECT_EQ(st.inconsistent_faces, 1u);
    EXPECT_EQ(check_invariants(m), "");
}

TEST(HalfEdgeMesh, AFaceRepeatedManyTimesIsRejectedInConstantTimeEach)
{
    // Issue 11: 200,000 copies of one OBJ face took 44 s (each check walked every copy).
    TriMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.faces.assign(200'000, Face{0, 1, 2});
    const auto t0 = std::chrono::steady_clock::now();
    HalfEdgeBuildStats st;
    const HalfEdgeMesh h = build_half_edge_mesh(m, &st);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(h.face_count(), 1u);
    EXPECT_EQ(st.skipped_faces(), 199'999u);
    EXPECT_EQ(check_invariants(h), "");
    EXPECT_LT(seconds, 5.0) << "linear: a few ms; quadratic: tens of seconds";
}

TEST(HalfEdgeMesh, SplitsBowTieVertexAndSkipsDegenerateFaces)
{
    TriMesh t;
    t.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
    t.colors = {{1, 2, 3}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    t.faces = {{0, 1, 2}, {0, 3, 4}, {1, 1, 2}};
    HalfEdgeBuildStats st;
    const HalfEdgeMesh m = build_half_edge_mesh(t, &st);
    EXPECT_EQ(st.degenerate_faces, 1u);
    EXPECT_EQ(st.non_manifold_vertices, 1u);
    EXPECT_EQ(st.duplicated_vertices, 1u);
    ASSERT_EQ(m.vertex_count(), 6u);
    EXPECT_EQ(m.positions[5], m.positions[0]);
    EXPECT_EQ(m.colors[5], m.colors[0]);
    EXPECT_EQ(m.face_count(), 2u);
    EXPECT_EQ(check_invariants(m), "");
    EXPECT_EQ(count_boundary_loops(m), 2u);
}

} // namespace
} // namespace colorsurf
