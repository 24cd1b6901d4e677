// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/checks.h"
#include "support/mesh_fixtures.h"

#include <cmath>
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

TEST(CountFolds, OnlyFacesTurnedMoreThan120DegreesApartFold)
{
    const FoldStats flat = count_folds(test::grid_mesh(5, 6));
    EXPECT_EQ(flat.interior_edges, 69u - 18u); // 69 edges, 18 of them on the border
    EXPECT_EQ(flat.folded_edges, 0u);
    EXPECT_DOUBLE_EQ(flat.share(), 0.0);
    // Two triangles on the edge (0, 1): the second's corner swung about it by an angle a, the
    // faces' normals a apart (wound either way).
    for (const double degrees : {0.0, 90.0, 110.0, 130.0, 170.0})
        for (const bool reversed : {false, true})
        {
            const double a = degrees * 3.14159265358979323846 / 180.0;
            TriMesh m;
            m.positions = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0.5f, 1, 0),
                           Vec3f(0.5f, -float(std::cos(a)), float(std::sin(a)))};
            m.faces = {{0, 1, 2}, reversed ? Face{0, 1, 3} : Face{1, 0, 3}};
            const FoldStats f = count_folds(m);
            EXPECT_EQ(f.interior_edges, 1u);
            EXPECT_EQ(f.folded_edges, degrees > 120.0 ? 1u : 0u) << degrees;
        }
}

} // namespace
} // namespace colorsurf::mesh
