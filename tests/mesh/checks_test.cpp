// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/checks.h"
#include "support/mesh_fixtures.h"

#include <gtest/gtest.h>

namespace colorsurf::mesh
{
namespace
{

TEST(MeshStats, CountsAGrid)
{
    const std::uint32_t rows = 4;
    const std::uint32_t cols = 6;
    const MeshStats st = mesh_stats(test::grid_mesh(rows, cols));
    EXPECT_EQ(st.vertices, rows * cols);
    EXPECT_EQ(st.faces, 2u * (rows - 1) * (cols - 1));
    // Horizontal + vertical + one diagonal per cell.
    EXPECT_EQ(st.edges, rows * (cols - 1) + cols * (rows - 1) + (rows - 1) * (cols - 1));
    EXPECT_EQ(st.boundary_edges, 2u * (rows - 1 + cols - 1));
    EXPECT_EQ(st.boundary_loops, 1u);
    EXPECT_EQ(st.components, 1u);
    EXPECT_TRUE(st.is_clean_manifold());
    EXPECT_DOUBLE_EQ(st.edge_min, 1.0);
    EXPECT_NEAR(st.edge_max, std::sqrt(2.0), 1e-6);
    EXPECT_NEAR(st.area, double((rows - 1) * (cols - 1)), 1e-9);
}

TEST(MeshStats, ClosedSphere)
{
    const MeshStats st = mesh_stats(test::uv_sphere(6, 10));
    EXPECT_EQ(st.boundary_edges, 0u);
    EXPECT_EQ(st.boundary_loops, 0u);
    EXPECT_EQ(long(st.vertices) - long(st.edges) + long(st.faces), 2);
}

TEST(MeshStats, ReportsEveryDefect)
{
    TriMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0},  {0, 1, 0},   {0, -1, 0}, {0, 0, 1},
                   {5, 5, 5}, {-1, 1, 0}, {-1, -1, 0}, {2, 0, 0}};
    m.faces = {
        {0, 1, 2}, {1, 0, 3}, {0, 1, 4}, // three faces on edge 0-1
        {0, 6, 7},                       // bow tie at 0 (touches only at the vertex)
        {1, 8, 8},                       // repeated index
        {2, 4, 2},                       // repeated index
    };
    const MeshStats st = mesh_stats(m);
    EXPECT_EQ(st.non_manifold_edges, 1u);
    EXPECT_EQ(st.degenerate_faces, 2u);
    EXPECT_EQ(st.isolated_vertices, 1u); // vertex 5
    EXPECT_GE(st.non_manifold_vertices, 1u);
    EXPECT_FALSE(st.is_clean_manifold());
    TriMesh flipped;
    flipped.positions = {{0, 0, 0},  {1, 0, 0},  {0, 1, 0}, {0, -1, 0},
                         {10, 0, 0}, {11, 0, 0}, {10, 1, 0}};
    flipped.faces = {{0, 1, 2}, {0, 1, 3}, {4, 5, 6}};
    const MeshStats f = mesh_stats(flipped);
    EXPECT_EQ(f.inconsistent_edges, 1u);
    EXPECT_EQ(f.components, 2u);
}

} // namespace
} // namespace colorsurf::mesh
