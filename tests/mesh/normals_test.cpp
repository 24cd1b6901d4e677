// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/normals.h"
#include "support/mesh_fixtures.h"

#include <cmath>
#include <gtest/gtest.h>
#include <random>

namespace colorsurf::mesh
{
namespace
{

double angle_deg(const Vec3f& a, const Vec3f& b)
{
    return std::acos(std::clamp(double(a.normalized().dot(b.normalized())), -1.0, 1.0)) * 180.0 /
           3.14159265358979323846;
}

class SphereNormals : public testing::TestWithParam<NormalWeighting>
{
};

TEST_P(SphereNormals, PointOutwardAlongTheAnalyticNormal)
{
    const TriMesh sphere = test::uv_sphere(40, 80, 2.0f);
    const std::vector<Vec3f> n = vertex_normals(sphere, GetParam());
    ASSERT_EQ(n.size(), sphere.vertex_count());
    double worst = 0.0;
    for (std::size_t v = 0; v < n.size(); ++v)
    {
        EXPECT_NEAR(n[v].norm(), 1.0f, 1e-5f);
        worst = std::max(worst, angle_deg(n[v], sphere.positions[v]));
    }
    // The UV sphere's quads are split along one diagonal, which tilts unweighted normals most.
    EXPECT_LT(worst, GetParam() == NormalWeighting::Unweighted ? 2.5 : 1.0);
}

INSTANTIATE_TEST_SUITE_P(Normals, SphereNormals,
                         testing::Values(NormalWeighting::Unweighted, NormalWeighting::Area,
                                         NormalWeighting::Angle),
                         [](const testing::TestParamInfo<NormalWeighting>& p)
                         {
                             switch (p.param)
                             {
                             case NormalWeighting::Unweighted:
                                 return "Unweighted";
                             case NormalWeighting::Area:
                                 return "Area";
                             case NormalWeighting::Angle:
                                 break;
                             }
                             return "Angle";
                         });

// The angle weights come from a polynomial arctangent: against std::atan2 in double on a mesh
// with every kind of corner (sharp, right, obtuse: a jittered icosphere, edges ~0.15 long),
// the normals agree.
TEST(Normals, AngleWeightsMatchTheExactAnglesOnAnIrregularMesh)
{
    TriMesh mesh = test::icosphere(3);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> jitter(-0.04f, 0.04f);
    for (Vec3f& p : mesh.positions)
        p += Vec3f(jitter(rng), jitter(rng), jitter(rng));
    std::vector<Vec3d> exact(mesh.vertex_count(), Vec3d::Zero());
    for (const Face& t : mesh.faces)
        for (int k = 0; k < 3; ++k)
        {
            const Vec3d a = mesh.positions[t[k]].cast<double>();
            const Vec3d u = mesh.positions[t[(k + 1) % 3]].cast<double>() - a;
            const Vec3d v = mesh.positions[t[(k + 2) % 3]].cast<double>() - a;
            const Vec3d n = u.cross(v);
            exact[t[k]] += std::atan2(n.norm(), u.dot(v)) * n.normalized();
        }
    const std::vector<Vec3f> n = vertex_normals(mesh, NormalWeighting::Angle);
    double worst = 0.0; // radians, from atan2 in double (acos of a float dot cannot see 0.02 deg)
    for (std::size_t v = 0; v < n.size(); ++v)
    {
        const Vec3d a = n[v].cast<double>(), b = exact[v];
        worst = std::max(worst, std::atan2(a.cross(b).norm(), a.dot(b)));
    }
    EXPECT_LT(worst, 1e-4);
}

TEST(Normals, FaceNormalsOfASphereAreOutwardUnitVectors)
{
    const TriMesh sphere = test::uv_sphere(12, 24);
    const std::vector<Vec3f> n = face_normals(sphere);
    for (std::size_t f = 0; f < n.size(); ++f)
    {
        Vec3f centroid = Vec3f::Zero();
        for (auto v : sphere.faces[f])
            centroid += sphere.positions[v] / 3.0f;
        EXPECT_NEAR(n[f].norm(), 1.0f, 1e-5f);
        EXPECT_LT(angle_deg(n[f], centroid), 10.0);
    }
}

TEST(Normals, FlatGridIsUpEverywhereAndIsolatedVerticesKeepTheirs)
{
    TriMesh grid = test::grid_mesh(4, 5);
    grid.positions.emplace_back(9.0f, 9.0f, 9.0f); // in no face
    grid.colors.push_back({});
    grid.normals.assign(grid.vertex_count(), Vec3f(1.0f, 0.0f, 0.0f));
    // A zero-area face must not disturb anything.
    grid.faces.push_back({0, 1, 2});
    grid.positions[2] = grid.positions[1];
    compute_normals(grid, NormalWeighting::Area);
    for (std::size_t v = 0; v + 1 < grid.vertex_count(); ++v)
    {
        if (v != 2 && v != 1)
        {
            EXPECT_LT(angle_deg(grid.normals[v], Vec3f(0, 0, 1)), 1e-3) << v;
        }
    }
    EXPECT_EQ(grid.normals.back(), Vec3f(1.0f, 0.0f, 0.0f));
    const std::vector<Vec3f> fn = face_normals(grid);
    EXPECT_EQ(fn.back(), Vec3f::Zero());
}

// Issue 27: at edges below ~1e-10 or above ~1e9 the float squares of the cross products were 0
// or infinite, and every normal came out 0 (a mesh of a scan 1e-12 or 1e15 tall).
TEST(Normals, Issue27_AreTheSameInAnyUnit)
{
    const TriMesh unit = test::icosphere(2);
    const std::vector<Vec3f> expected = vertex_normals(unit, NormalWeighting::Angle);
    for (const float size : {1e-30f, 1e-12f, 1e15f, 1e30f})
        for (const NormalWeighting w :
             {NormalWeighting::Unweighted, NormalWeighting::Area, NormalWeighting::Angle})
        {
            TriMesh m = unit;
            for (Vec3f& p : m.positions)
                p *= size;
            const std::vector<Vec3f> n = vertex_normals(m, w);
            const std::vector<Vec3f> f = face_normals(m);
            for (std::size_t v = 0; v < n.size(); ++v)
                ASSERT_LT(angle_deg(n[v], expected[v]), 1.0) << size << " vertex " << v;
            for (std::size_t k = 0; k < f.size(); ++k)
                ASSERT_NEAR(f[k].norm(), 1.0f, 1e-5f) << size << " face " << k;
        }
}

} // namespace
} // namespace colorsurf::mesh
