// SPDX-License-Identifier: MIT
// reconstruct (issue 31): a surface through an unorganized cloud, on points of known surfaces:
// manifold, oriented, covering the truth's area, its vertices the input points.
#include "colorsurf/mesh/checks.h"
#include "colorsurf/mesh/reconstruct.h"
#include "colorsurf/pipeline/job.h"
#include "colorsurf/synth/synth.h"

#include <algorithm>
#include <cmath>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <iterator>
#include <memory>
#include <numbers>
#include <numeric>
#include <random>

namespace colorsurf
{
namespace
{

// The synth scan's points in a random order, one line, without scan channels.
ScanCloud reconstruct_shuffled(const ScanCloud& cloud)
{
    std::vector<std::uint32_t> order(cloud.size());
    std::iota(order.begin(), order.end(), 0u);
    std::mt19937_64 rng(11);
    std::shuffle(order.begin(), order.end(), rng);
    ScanCloud out;
    for (const std::uint32_t i : order)
    {
        out.positions.push_back(cloud.positions[i]);
        out.colors.push_back(cloud.colors[i]);
    }
    out.line_offsets = {0, std::uint32_t(out.size())};
    return out;
}

// n points spread evenly over the unit sphere (a Fibonacci lattice), a little jittered.
std::vector<Vec3f> reconstruct_sphere_points(std::size_t n)
{
    std::vector<Vec3f> out;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> jitter(-0.2, 0.2);
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (std::size_t i = 0; i < n; ++i)
    {
        const double z = 1.0 - 2.0 * (double(i) + 0.5 + jitter(rng)) / double(n);
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        const double a = golden * double(i) + jitter(rng) * 0.1;
        out.push_back(Vec3d(r * std::cos(a), r * std::sin(a), z).normalized().cast<float>());
    }
    return out;
}

TEST(Reconstruct, ASphereIsClosedManifoldAndOutward)
{
    if (!mesh::have_reconstruction())
        GTEST_SKIP() << "built without CGAL";
    TriMesh m;
    m.positions = reconstruct_sphere_points(20'000);
    const mesh::ReconstructResult r = mesh::reconstruct_surface(m.positions);
    m.faces = r.faces;
    const mesh::MeshStats s = mesh::mesh_stats(m);
    EXPECT_TRUE(s.is_clean_manifold());
    EXPECT_EQ(s.non_manifold_edges, 0u);
    EXPECT_LE(s.boundary_loops, 2u);
    EXPECT_EQ(s.components, 1u);
    EXPECT_GE(r.used_points, m.positions.size() - 10);
    // An inscribed polyhedron: a little less than the sphere's 4 pi.
    EXPECT_NEAR(s.area, 4.0 * std::numbers::pi, 0.01 * 4.0 * std::numbers::pi);
    double volume = 0.0;
    for (const Face& f : m.faces)
        volume += m.positions[f[0]].cast<double>().dot(
                      m.positions[f[1]].cast<double>().cross(m.positions[f[2]].cast<double>())) /
                  6.0;
    EXPECT_NEAR(volume, 4.0 / 3.0 * std::numbers::pi, 0.02 * 4.0 / 3.0 * std::numbers::pi)
        << "faces outward";
}

TEST(Reconstruct, AShuffledLaserScanKeepsItsPointsAndColors)
{
    if (!mesh::have_reconstruction())
        GTEST_SKIP() << "built without CGAL";
    synth::SynthParams sp;
    sp.object = synth::SynthObject::Sphere;
    sp.lines = 120;
    sp.points_per_line = 60;
    const ScanCloud scan = reconstruct_shuffled(synth::synthesize(sp).cloud);
    // Through the registered step, as the job runs it.
    const pipeline::Step& step = *pipeline::find_step("reconstruct");
    pipeline::JobState state{scan, {}, {}};
    const pipeline::StepReport report = pipeline::run_step(step, state, step.defaults());
    EXPECT_EQ(state.cloud.positions, scan.positions);
    EXPECT_EQ(state.cloud.colors, scan.colors);
    ASSERT_TRUE(state.has_mesh());
    const TriMesh m = to_tri_mesh(state.cloud, *state.faces);
    const mesh::MeshStats s = mesh::mesh_stats(m);
    EXPECT_EQ(s.non_manifold_edges, 0u);
    EXPECT_EQ(s.non_manifold_vertices, 0u);
    EXPECT_EQ(s.inconsistent_edges, 0u);
    // The scan misses a cap of a half sample at each pole (the rays are horizontal).
    const double cap = 2.0 * std::numbers::pi * 50.0 * (0.5 * 100.0 / 60.0);
    const double truth = std::numbers::pi * 100.0 * 100.0 - 2.0 * cap;
    EXPECT_NEAR(s.area, truth, 0.03 * truth);
    EXPECT_LE(s.boundary_loops, 4u);
    // Every face lies on the sphere: its centroid within the chord's sag.
    double worst = 0.0;
    for (const Face& f : m.faces)
    {
        const Vec3d c =
            (m.positions[f[0]] + m.positions[f[1]] + m.positions[f[2]]).cast<double>() / 3.0;
        worst = std::max(worst, std::abs((c - Vec3d(0, 0, 50)).norm() - 50.0));
    }
    EXPECT_LT(worst, 0.5);
    EXPECT_EQ(report.extra["used_points"].get<std::size_t>() > scan.size() * 99 / 100, true);
    // Normals point outwards (the faces do).
    std::size_t outward = 0;
    for (std::size_t i = 0; i < state.cloud.size(); ++i)
        outward +=
            state.cloud.normals[i].cast<double>().dot(state.cloud.world(i) - Vec3d(0, 0, 50)) > 0.0;
    EXPECT_GT(outward, state.cloud.size() * 99 / 100);
}

TEST(Reconstruct, TheSameCloudGivesNearlyTheSameSurfaceEveryRun)
{
    if (!mesh::have_reconstruction())
        GTEST_SKIP() << "built without CGAL";
    // A regular grid (a synth scan) has many ties between equal priorities; the allocations
    // between the runs move CGAL's edges to other addresses.
    synth::SynthParams sp;
    sp.lines = 24;
    sp.points_per_line = 80;
    const ScanCloud scan = synth::synthesize(sp).cloud;
    const std::vector<Face> first = mesh::reconstruct_surface(scan.positions).faces;
    std::vector<std::unique_ptr<int[]>> noise;
    for (int i = 0; i < 1000; ++i)
        noise.push_back(std::make_unique<int[]>(std::size_t(1 + i % 37)));
    const std::vector<Face> second = mesh::reconstruct_surface(scan.positions).faces;
    std::vector<Face> only;
    std::set_symmetric_difference(first.begin(), first.end(), second.begin(), second.end(),
                                  std::back_inserter(only));
    // Not yet bit for bit: CGAL still orders some of its work by address (8 to 20 of 1,976 faces
    // differ here, issue 31); the same surface but for a few faces.
    EXPECT_LE(only.size(), first.size() / 20)
        << "of " << first.size() << " and " << second.size() << " faces";
}

TEST(Reconstruct, FlatPointsGiveNoSurface)
{
    if (!mesh::have_reconstruction())
        GTEST_SKIP() << "built without CGAL";
    std::vector<Vec3f> plane;
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 10; ++j)
            plane.emplace_back(float(i), float(j), 0.0f);
    const mesh::ReconstructResult r = mesh::reconstruct_surface(plane);
    EXPECT_TRUE(r.flat);
    EXPECT_TRUE(r.faces.empty());
    EXPECT_THAT([&] { (void)mesh::reconstruct_surface(plane, {.radius_ratio = 0.0}); },
                testing::ThrowsMessage<InvalidParameter>(
                    testing::HasSubstr("ReconstructParams.radius_ratio")));
}

} // namespace
} // namespace colorsurf
