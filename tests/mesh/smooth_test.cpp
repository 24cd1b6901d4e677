// SPDX-License-Identifier: MIT
// Tests of mesh/smooth.h against what each method promises (SPEC §8): noise falls, Laplace
// shrinks, Taubin does not, implicit Desbrun survives steps that blow the explicit one up,
// borders stay, planes stay planar.
#include "colorsurf/core/error.h"
#include "colorsurf/mesh/adjacency.h"
#include "colorsurf/mesh/smooth.h"
#include "support/mesh_fixtures.h"

#include <Eigen/SparseLU>
#include <cmath>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <random>
#include <tbb/global_control.h>

namespace colorsurf
{
namespace
{

using mesh::MeshSmoothParams;
using mesh::SmoothMethod;
using mesh::SmoothWeights;

// An icosphere of radius 1 with radial noise of sigma `noise` (fixed seed).
TriMesh noisy_sphere(float noise, std::uint32_t levels = 4)
{
    TriMesh m = test::icosphere(levels);
    std::mt19937 rng(7);
    std::normal_distribution<float> n(0.0f, noise);
    for (Vec3f& p : m.positions)
        p *= 1.0f + n(rng);
    m.colors.assign(m.positions.size(), Rgb8{200, 100, 50});
    return m;
}

double rms_from_unit_sphere(const TriMesh& m)
{
    double s = 0.0;
    for (const Vec3f& p : m.positions)
        s += std::pow(double(p.norm()) - 1.0, 2);
    return std::sqrt(s / double(m.positions.size()));
}

double mean_radius(const TriMesh& m)
{
    double s = 0.0;
    for (const Vec3f& p : m.positions)
        s += p.norm();
    return s / double(m.positions.size());
}

TEST(MeshSmooth, EveryMethodLowersTheNoiseOfASphere)
{
    const TriMesh noisy = noisy_sphere(0.01f);
    const double before = rms_from_unit_sphere(noisy);
    for (const MeshSmoothParams& p :
         {MeshSmoothParams{.method = SmoothMethod::Laplace, .iterations = 3},
          MeshSmoothParams{.method = SmoothMethod::Taubin},
          MeshSmoothParams{.method = SmoothMethod::Taubin, .weights = SmoothWeights::Cotan},
          MeshSmoothParams{.method = SmoothMethod::Taubin, .weights = SmoothWeights::Fujiwara},
          MeshSmoothParams{.method = SmoothMethod::Desbrun, .step = 0.3},
          MeshSmoothParams{.method = SmoothMethod::Desbrun, .iterations = 3, .implicit = true}})
    {
        TriMesh m = noisy;
        const auto r = mesh::smooth_mesh(m, p);
        EXPECT_LT(rms_from_unit_sphere(m), 0.6 * before)
            << to_word(p.method) << " " << to_word(r.params.weights);
        EXPECT_EQ(m.colors, noisy.colors); // positions only
        EXPECT_GT(r.stats.rms_displacement, 0.0);
    }
}

TEST(MeshSmooth, LaplaceShrinksMoreWithEachIterationTaubinHardlyAtAll)
{
    const TriMesh sphere = test::uv_sphere(30, 60);
    double previous = mean_radius(sphere);
    double laplace_volume = 0.0;
    for (std::uint32_t n : {2u, 5u, 10u})
    {
        TriMesh m = sphere;
        const auto r = mesh::smooth_mesh(m, {.method = SmoothMethod::Laplace, .iterations = n});
        EXPECT_LT(mean_radius(m), previous) << n;
        previous = mean_radius(m);
        laplace_volume = r.stats.volume_change;
    }
    TriMesh t = sphere;
    const auto r = mesh::smooth_mesh(t, {.method = SmoothMethod::Taubin, .iterations = 10});
    EXPECT_LT(laplace_volume, 0.0);
    EXPECT_LT(std::abs(r.stats.volume_change), 0.1 * std::abs(laplace_volume))
        << "Taubin " << r.stats.volume_change << " vs Laplace " << laplace_volume;
    // μ from λ and k_PB (4.27): 1/λ + 1/μ = k_PB.
    EXPECT_NEAR(1.0 / r.params.lambda + 1.0 / r.params.mu, 0.1, 1e-12);
}

TEST(MeshSmooth, ImplicitDesbrunStaysFiniteWhereTheExplicitStepDivergesAndIsRefused)
{
    const TriMesh noisy = noisy_sphere(0.01f, 3);
    // The spread of the radii about their mean: the shape's noise, whatever the flow's shrink
    // (mean-curvature flow shrinks a sphere by design).
    auto spread = [](const TriMesh& m)
    {
        const double mean = mean_radius(m);
        double s = 0.0;
        for (const Vec3f& p : m.positions)
            s += p.allFinite() ? std::pow(double(p.norm()) - mean, 2) : 1e30;
        return std::sqrt(s / double(m.positions.size()));
    };
    TriMesh explicit_mesh = noisy, implicit_mesh = noisy;
    const MeshSmoothParams big_step{.method = SmoothMethod::Desbrun, .iterations = 10, .step = 5.0};
    // The explicit step diverges: an error naming the step and the implicit flow, the mesh as
    // it was (issue 27: it used to hand on the rougher mesh, exit 0).
    EXPECT_THAT([&] { (void)mesh::smooth_mesh(explicit_mesh, big_step); },
                testing::ThrowsMessage<InvalidParameter>(testing::AllOf(
                    testing::HasSubstr("diverged"), testing::HasSubstr("MeshSmoothParams.step 5"),
                    testing::HasSubstr("MeshSmoothParams.implicit"))));
    EXPECT_EQ(explicit_mesh.positions, noisy.positions);
    MeshSmoothParams implicit_step = big_step;
    implicit_step.implicit = true;
    const auto r = mesh::smooth_mesh(implicit_mesh, implicit_step);
    for (const Vec3f& p : implicit_mesh.positions)
        ASSERT_TRUE(p.allFinite());
    EXPECT_LT(spread(implicit_mesh), 0.5 * spread(noisy));
    EXPECT_NEAR(mean_radius(implicit_mesh), 1.0, 0.02); // the volume is kept
    EXPECT_GT(r.stats.solver_iterations, 0u);
}

// One implicit step against a direct solve of the same backward-Euler system, assembled here
// from its definition: (4A_i + dt sum_j w_ij) x'_i - dt sum_j w_ij x'_j = 4A_i x_i, w_ij = cot
// a + cot b, A_i the area of the faces around i, border vertices known (an open bumpy grid,
// no cotangent clamped).
TEST(MeshSmooth, ImplicitStepSolvesTheBackwardEulerSystem)
{
    TriMesh m = test::grid_mesh(14, 17);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> bump(-0.3f, 0.3f);
    for (Vec3f& p : m.positions)
        p += Vec3f(0.2f * bump(rng), 0.2f * bump(rng), bump(rng));
    const auto adj = mesh::build_adjacency(m.faces, m.vertex_count());
    const auto& x = m.positions;
    const auto corner_cot = [&](std::uint32_t i, std::uint32_t j, std::uint32_t o)
    {
        const Vec3d a = (x[i] - x[o]).cast<double>(), b = (x[j] - x[o]).cast<double>();
        return a.dot(b) / a.cross(b).norm();
    };
    double edge = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i)
        for (const std::uint32_t j : adj.neighbors_of(i))
            edge += double((x[j] - x[i]).norm()) / double(adj.neighbors.size());
    const double dt = edge * edge; // step 1
    const auto n = static_cast<int>(x.size());
    std::vector<Eigen::Triplet<double>> entries;
    Eigen::MatrixXd rhs(n, 3);
    for (int i = 0; i < n; ++i)
    {
        if (adj.kind[std::size_t(i)] != mesh::VertexKind::Interior)
        {
            entries.emplace_back(i, i, 1.0);
            rhs.row(i) = x[std::size_t(i)].cast<double>().transpose();
            continue;
        }
        double area = 0.0, sum = 0.0;
        for (std::size_t s = adj.offsets[std::size_t(i)]; s < adj.offsets[std::size_t(i) + 1]; ++s)
        {
            const std::uint32_t j = adj.neighbors[s];
            double w = 0.0;
            for (int k = 0; k < 2; ++k)
            {
                const std::uint32_t o = adj.opposite[2 * s + k];
                w += corner_cot(std::uint32_t(i), j, o);
                area += 0.25 * (x[j] - x[std::size_t(i)])
                                   .cast<double>()
                                   .cross((x[o] - x[std::size_t(i)]).cast<double>())
                                   .norm();
            }
            w = std::max(w, 0.0);
            sum += dt * w;
            entries.emplace_back(i, int(j), -dt * w);
        }
        entries.emplace_back(i, i, 4.0 * area + sum);
        rhs.row(i) = 4.0 * area * x[std::size_t(i)].cast<double>().transpose();
    }
    Eigen::SparseMatrix<double> a(n, n);
    a.setFromTriplets(entries.begin(), entries.end());
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(a);
    ASSERT_EQ(lu.info(), Eigen::Success);
    const Eigen::MatrixXd expected = lu.solve(rhs);

    TriMesh s = m;
    const auto r = mesh::smooth_mesh(
        s, {.method = SmoothMethod::Desbrun, .iterations = 1, .implicit = true, .step = 1.0});
    EXPECT_EQ(r.stats.clamped_cotangents, 0u);
    double worst = 0.0, moved = 0.0;
    for (int i = 0; i < n; ++i)
    {
        const Vec3d got = s.positions[std::size_t(i)].cast<double>();
        worst = std::max(worst, (got - expected.row(i).transpose()).norm());
        moved = std::max(moved, (got - x[std::size_t(i)].cast<double>()).norm());
    }
    EXPECT_LT(worst, 1e-4 * edge);
    EXPECT_GT(moved, 0.05 * edge) << "the step should move the bumps";
}

TEST(MeshSmooth, CotangentWeightsKeepAnIrregularPlaneFlatAndBordersStay)
{
    TriMesh m = test::grid_mesh(12, 15);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
    const auto adj = mesh::build_adjacency(m.faces, m.vertex_count());
    for (std::size_t i = 0; i < m.vertex_count(); ++i)
        if (adj.kind[i] == mesh::VertexKind::Interior)
            m.positions[i] += Vec3f(jitter(rng), jitter(rng), 0.0f); // irregular, still planar
    const TriMesh before = m;
    for (const MeshSmoothParams& p :
         {MeshSmoothParams{.method = SmoothMethod::Laplace, .weights = SmoothWeights::Cotan},
          MeshSmoothParams{.method = SmoothMethod::Desbrun},
          MeshSmoothParams{.method = SmoothMethod::Desbrun, .implicit = true}})
    {
        TriMesh s = before;
        const auto r = mesh::smooth_mesh(s, p);
        for (std::size_t i = 0; i < s.vertex_count(); ++i)
        {
            EXPECT_NEAR(s.positions[i].z(), 0.0f, 1e-5f);
            if (adj.kind[i] == mesh::VertexKind::Boundary)
            {
                EXPECT_EQ(s.positions[i], before.positions[i]);
            }
        }
        EXPECT_EQ(r.stats.fixed_boundary, 2u * (12 + 15) - 4);
    }
}

TEST(MeshSmooth, SmoothBoundaryMovesBorderVerticesAlongTheBorderOnly)
{
    // A square grid whose straight borders are jagged in the plane: smoothing the border
    // straightens it, and border vertices never leave z = 0 or the border.
    TriMesh m = test::grid_mesh(8, 8);
    for (std::uint32_t c = 1; c + 1 < 8; ++c)
        m.positions[c].y() += (c % 2 ? 0.2f : -0.2f); // the first row's border zig-zags
    TriMesh s = m;
    const auto r = mesh::smooth_mesh(s, {.method = SmoothMethod::Laplace, .smooth_boundary = true});
    EXPECT_EQ(r.stats.fixed_boundary, 4u); // the square's corners, which smoothing would round
    double before = 0.0, after = 0.0;
    for (std::uint32_t c = 1; c + 1 < 8; ++c)
    {
        before += std::abs(m.positions[c].y());
        after += std::abs(s.positions[c].y());
        EXPECT_NEAR(s.positions[c].z(), 0.0f, 1e-6f);
    }
    EXPECT_LT(after, 0.5 * before);
}

TEST(MeshSmooth, DegenerateNonManifoldIsolatedAndColorlessInputsNeverGiveNaN)
{
    TriMesh m = test::grid_mesh(5, 5);
    m.colors.clear();
    m.positions.emplace_back(9.0f, 9.0f, 9.0f); // isolated
    m.positions.emplace_back(2.0f, 2.0f, 0.0f); // a copy of vertex 12: zero-area faces
    const auto copy = static_cast<std::uint32_t>(m.positions.size() - 1);
    m.faces.push_back({12, copy, 13});
    m.faces.push_back({12, 12, 13}); // repeats a vertex
    m.faces.push_back({0, 1, 6});    // edge 0-1 now on three faces: non-manifold
    for (const SmoothMethod method :
         {SmoothMethod::Laplace, SmoothMethod::Taubin, SmoothMethod::Desbrun})
        for (const bool implicit : {false, true})
            for (const SmoothWeights w :
                 {SmoothWeights::Uniform, SmoothWeights::Fujiwara, SmoothWeights::Cotan})
            {
                TriMesh s = m;
                const auto r =
                    mesh::smooth_mesh(s, {.method = method, .weights = w, .implicit = implicit});
                for (const Vec3f& p : s.positions)
                    ASSERT_TRUE(p.allFinite()) << to_word(method) << implicit << to_word(w);
                EXPECT_EQ(r.stats.isolated, 1u);
                EXPECT_EQ(r.stats.degenerate_faces, 1u);
                EXPECT_GE(r.stats.fixed_non_manifold, 2u);
                EXPECT_EQ(s.positions[m.positions.size() - 2], m.positions[m.positions.size() - 2]);
            }
    TriMesh empty;
    EXPECT_NO_THROW((void)mesh::smooth_mesh(empty, {}));
}

// Two closed octahedra touching at one vertex: every edge has two faces, so only the walk round
// the shared vertex tells it has two fans. It stays; an open fan glued to a closed one, too.
TEST(MeshSmooth, AVertexWithTwoFansIsNonManifoldAndStays)
{
    TriMesh m;
    auto octahedron = [&](const Vec3f& c, bool share)
    {
        const Vec3f d[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
        std::uint32_t id[6];
        for (int k = 0; k < 6; ++k)
        {
            if (share && k == 1)
            {
                id[k] = 0; // the first octahedron's +x tip is this one's -x tip
                continue;
            }
            id[k] = static_cast<std::uint32_t>(m.positions.size());
            m.positions.push_back(c + d[k]);
        }
        for (const int x : {0, 1})
            for (const int y : {2, 3})
                for (const int z : {4, 5})
                {
                    Face f{id[x], id[y], id[z]};
                    if (((x == 0) != (y == 2)) != (z == 4))
                        std::swap(f[1], f[2]);
                    m.faces.push_back(f);
                }
    };
    octahedron(Vec3f(-1, 0, 0), false); // vertex 0 is its +x tip, at the origin
    octahedron(Vec3f(1, 0, 0), true);
    const auto adj = mesh::build_adjacency(m.faces, m.vertex_count());
    EXPECT_EQ(adj.kind[0], mesh::VertexKind::NonManifold);
    for (std::size_t i = 1; i < m.vertex_count(); ++i)
        EXPECT_EQ(adj.kind[i], mesh::VertexKind::Interior) << i;
    TriMesh s = m;
    const auto r = mesh::smooth_mesh(s, {.method = SmoothMethod::Laplace});
    EXPECT_EQ(r.stats.fixed_non_manifold, 1u);
    EXPECT_EQ(s.positions[0], m.positions[0]);

    // Drop one face of the second octahedron: an open fan at vertex 0 beside a closed one.
    m.faces.pop_back();
    const auto open = mesh::build_adjacency(m.faces, m.vertex_count());
    EXPECT_EQ(open.kind[0], mesh::VertexKind::NonManifold);
}

// Taubin with a mu far below -lambda amplifies the rough part of the mesh instead of damping
// it: refused naming mu, never handed on (issue 27).
TEST(MeshSmooth, AnAmplifyingTaubinPairIsRefusedNamingMu)
{
    TriMesh m = noisy_sphere(0.01f);
    const TriMesh before = m;
    EXPECT_THAT([&] { (void)mesh::smooth_mesh(m, {.mu = -5.0, .iterations = 20}); },
                testing::ThrowsMessage<InvalidParameter>(
                    testing::AllOf(testing::HasSubstr("diverged"),
                                   testing::HasSubstr("MeshSmoothParams.mu closer to -lambda"))));
    EXPECT_EQ(m.positions, before.positions);
}

// moved_vertices counts what moved: on a regular flat grid the umbrella of every interior
// vertex is the vertex itself, so Laplace moves nothing (it used to report every free vertex).
TEST(MeshSmooth, MovedCountsTheVerticesThatMovedNotTheOnesFreeTo)
{
    TriMesh flat = test::grid_mesh(6, 7);
    const auto still = mesh::smooth_mesh(flat, {.method = SmoothMethod::Laplace});
    EXPECT_EQ(still.stats.moved, 0u);
    TriMesh bumpy = test::grid_mesh(6, 7);
    bumpy.positions[2 * 7 + 3].z() = 1.0f;
    const auto moved = mesh::smooth_mesh(bumpy, {.method = SmoothMethod::Laplace});
    EXPECT_GT(moved.stats.moved, 1u);
    EXPECT_LE(moved.stats.moved, std::size_t(4 * 5)); // interior vertices only
}

TEST(MeshSmooth, SameResultForAnyThreadCountAndBadParametersAreNamed)
{
    const TriMesh noisy = noisy_sphere(0.01f);
    for (const SmoothWeights w : {SmoothWeights::Uniform, SmoothWeights::Cotan})
    {
        TriMesh one = noisy, many = noisy;
        {
            tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
            (void)mesh::smooth_mesh(one, {.weights = w});
        }
        (void)mesh::smooth_mesh(many, {.weights = w});
        EXPECT_EQ(one.positions, many.positions);
    }
    EXPECT_THAT(
        [] { (void)mesh::resolve({.lambda = 1.5}); },
        testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("MeshSmoothParams.lambda")));
    EXPECT_THAT([] { (void)mesh::resolve({.lambda = 0.5, .mu = -0.4}); },
                testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("MeshSmoothParams.mu")));
    EXPECT_THAT([] { (void)mesh::resolve({.iterations = 0}); },
                testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("iterations")));
}

} // namespace
} // namespace colorsurf
