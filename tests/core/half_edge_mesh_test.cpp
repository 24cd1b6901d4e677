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

std::size_t live_faces(const HalfEdgeMesh& m)
{
    return std::size_t(std::count(m.face_deleted.begin(), m.face_deleted.end(), 0));
}
std::size_t live_vertices(const HalfEdgeMesh& m)
{
    return std::size_t(std::count(m.vertex_deleted.begin(), m.vertex_deleted.end(), 0));
}
std::size_t live_edges(const HalfEdgeMesh& m)
{
    return std::size_t(std::count(m.halfedge_deleted.begin(), m.halfedge_deleted.end(), 0)) / 2;
}
long euler(const HalfEdgeMesh& m)
{
    return long(live_vertices(m)) - long(live_edges(m)) + long(live_faces(m));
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

TEST(HalfEdgeMesh, CollapsesKeepInvariantsAndEuler)
{
    for (const TriMesh& input : {grid_mesh(9, 9), uv_sphere(10, 14)})
    {
        HalfEdgeMesh m = build_half_edge_mesh(input);
        if (m.colors.empty())
            m.colors.assign(m.vertex_count(), Rgb8{1, 2, 3});
        const long chi = euler(m);
        std::mt19937 rng(7);
        std::size_t collapsed = 0;
        for (int attempt = 0; attempt < 400; ++attempt)
        {
            const std::uint32_t h = std::uint32_t(rng() % m.halfedge_count());
            if (m.halfedge_deleted[h] || !is_collapse_ok(m, h))
                continue;
            const std::size_t faces_before = live_faces(m);
            const std::uint32_t keep = m.to[h];
            const Rgb8 color = m.colors[keep];
            const std::size_t on_edge =
                std::size_t(!m.is_boundary(h)) + std::size_t(!m.is_boundary(m.opposite[h]));
            collapse_edge(m, h);
            ++collapsed;
            ASSERT_EQ(check_invariants(m), "") << "after collapse " << collapsed;
            EXPECT_EQ(live_faces(m), faces_before - on_edge);
            EXPECT_EQ(euler(m), chi);
            EXPECT_EQ(m.colors[keep], color);
        }
        EXPECT_GT(collapsed, 20u);
        garbage_collection(m);
        EXPECT_EQ(check_invariants(m), "");
        EXPECT_EQ(euler(m), chi);
        EXPECT_EQ(m.face_count(), live_faces(m));
        const HalfEdgeMesh rebuilt = build_half_edge_mesh(to_tri_mesh(m));
        EXPECT_EQ(rebuilt.face_count(), m.face_count());
    }
}

TEST(HalfEdgeMesh, RefusesCollapsesThatBreakTheManifold)
{
    TriMesh tet;
    tet.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    tet.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
    const HalfEdgeMesh m = build_half_edge_mesh(tet);
    ASSERT_EQ(check_invariants(m), "");
    for (std::uint32_t h = 0; h < m.halfedge_count(); ++h)
        EXPECT_FALSE(is_collapse_ok(m, h)) << h;
    // A lone triangle: collapsing any edge would leave a dangling edge.
    TriMesh tri;
    tri.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    tri.faces = {{0, 1, 2}};
    const HalfEdgeMesh one = build_half_edge_mesh(tri);
    for (std::uint32_t h = 0; h < one.halfedge_count(); ++h)
        EXPECT_FALSE(is_collapse_ok(one, h));
}

TEST(HalfEdgeMesh, CollapseFlipTest)
{
    const HalfEdgeMesh m = build_half_edge_mesh(grid_mesh(5, 5));
    const std::uint32_t v = 2 * 5 + 2;
    const std::uint32_t h = m.find_halfedge(v, v + 1);
    ASSERT_NE(h, kNoIndex);
    const Vec3f mid = 0.5f * (m.positions[v] + m.positions[v + 1]);
    EXPECT_FALSE(collapse_flips(m, h, mid));
    EXPECT_TRUE(collapse_flips(m, h, Vec3f(10.0f, 2.0f, 0.0f)));
}

TEST(HalfEdgeMesh, SplitsInterpolateChannelsAndKeepInvariants)
{
    for (const TriMesh& input : {grid_mesh(6, 6), uv_sphere(6, 8)})
    {
        TriMesh with_normals = input;
        with_normals.normals.assign(input.vertex_count(), Vec3f(0.0f, 0.0f, 1.0f));
        HalfEdgeMesh m = build_half_edge_mesh(with_normals);
        if (m.colors.empty())
            m.colors.assign(m.vertex_count(), Rgb8{10, 20, 30});
        const long chi = euler(m);
        std::mt19937 rng(3);
        for (int i = 0; i < 60; ++i)
        {
            const std::uint32_t h = std::uint32_t(rng() % m.halfedge_count());
            const std::uint32_t a = m.from(h);
            const std::uint32_t b = m.to[h];
            const std::size_t faces_before = live_faces(m);
            const std::size_t on_edge =
                std::size_t(!m.is_boundary(h)) + std::size_t(!m.is_boundary(m.opposite[h]));
            const std::uint32_t w = split_edge(m, h, 0.25f);
            ASSERT_EQ(check_invariants(m), "") << "after split " << i;
            EXPECT_EQ(live_faces(m), faces_before + on_edge);
            EXPECT_EQ(euler(m), chi);
            EXPECT_TRUE(m.positions[w].isApprox(m.positions[a] +
                                                0.25f * (m.positions[b] - m.positions[a])));
            EXPECT_NEAR(m.colors[w].r, m.colors[a].r + 0.25 * (m.colors[b].r - m.colors[a].r), 0.5);
            EXPECT_NEAR(m.normals[w].norm(), 1.0f, 1e-5f);
            EXPECT_EQ(m.from(h), a);
            EXPECT_EQ(m.to[h], w);
        }
    }
}

} // namespace
} // namespace colorsurf
