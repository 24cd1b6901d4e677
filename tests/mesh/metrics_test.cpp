// SPDX-License-Identifier: MIT
// Tests of mesh/metrics.h: a surface is at distance 0 from itself, a shifted sphere at the
// shift, distances agree with a brute-force search over every face, colors compare as they
// should (RGB and ΔE76 against known values).
#include "colorsurf/core/color.h"
#include "colorsurf/core/error.h"
#include "colorsurf/mesh/metrics.h"
#include "support/mesh_fixtures.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <numeric>
#include <random>
#include <tbb/global_control.h>

namespace colorsurf
{
namespace
{

using mesh::compare_surfaces;

TriMesh colored_sphere(std::uint32_t levels)
{
    TriMesh m = test::icosphere(levels);
    m.colors.resize(m.vertex_count());
    for (std::size_t i = 0; i < m.vertex_count(); ++i)
        m.colors[i] = m.positions[i].z() > 0 ? Rgb8{220, 30, 30} : Rgb8{30, 30, 220};
    return m;
}

// Distance from p to segment ab.
double segment_distance(const Vec3d& p, const Vec3d& a, const Vec3d& b)
{
    const Vec3d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    return (a + t * ab - p).norm();
}

// Distance from p to triangle abc: to its plane when p projects inside, else to an edge.
double brute_triangle_distance(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c)
{
    const Vec3d n = (b - a).cross(c - a);
    if (n.squaredNorm() > 0)
    {
        const Vec3d u = n.normalized();
        const Vec3d q = p - (p - a).dot(u) * u;
        const bool inside = (b - a).cross(q - a).dot(n) >= 0 && (c - b).cross(q - b).dot(n) >= 0 &&
                            (a - c).cross(q - c).dot(n) >= 0;
        if (inside)
            return std::abs((p - a).dot(u));
    }
    return std::min(
        {segment_distance(p, a, b), segment_distance(p, b, c), segment_distance(p, c, a)});
}

TEST(Metrics, ASurfaceIsAtDistanceZeroFromItselfInShapeAndColor)
{
    const TriMesh m = colored_sphere(3);
    const mesh::CompareResult r = compare_surfaces(m, m, {.samples = 20'000});
    EXPECT_LT(r.hausdorff, 1e-5);
    EXPECT_LT(r.mean_distance, 1e-6);
    EXPECT_EQ(r.a_to_b.samples, m.vertex_count() + 20'000);
    ASSERT_TRUE(r.color_error.has_value());
    EXPECT_LT(r.color_error->mean, 1e-3);
    EXPECT_LT(r.color_error->p95, 1e-3);
    EXPECT_LT(r.color_error_delta_e->p95, 1e-3);
}

// Issue 27: vertices no face uses were sampled but measured to the faces only, so a mesh with
// any was far from itself (Hausdorff 168.6 on one file); and float samples made a clean one 1e-5
// from itself.
TEST(Metrics, Issue27_AMeshIsAtDistanceZeroFromItselfWhateverVerticesNoFaceUses)
{
    std::mt19937 rng(27);
    std::uniform_real_distribution<float> coord(-200.0f, 200.0f);
    for (int k = 0; k < 22; ++k)
    {
        TriMesh m = k % 2 == 0 ? colored_sphere(2) : test::icosphere(3);
        for (Vec3f& p : m.positions)
            p = p * (1.0f + float(k)) + Vec3f(float(k), -3.0f * float(k), 0.5f);
        const std::size_t used = m.vertex_count();
        const std::size_t unused = k == 0 ? 0 : std::size_t(50 * k);
        for (std::size_t i = 0; i < unused; ++i) // stray points, then all shuffled
        {
            m.positions.emplace_back(coord(rng), coord(rng), coord(rng));
            if (m.has_colors())
                m.colors.push_back({0, 255, 0});
        }
        std::vector<std::uint32_t> to(m.vertex_count());
        std::iota(to.begin(), to.end(), 0u);
        std::shuffle(to.begin(), to.end(), rng);
        TriMesh shuffled = m;
        for (std::size_t v = 0; v < m.vertex_count(); ++v)
        {
            shuffled.positions[to[v]] = m.positions[v];
            if (m.has_colors())
                shuffled.colors[to[v]] = m.colors[v];
        }
        for (Face& f : shuffled.faces)
            for (std::uint32_t& v : f)
                v = to[v];
        m = std::move(shuffled);
        ASSERT_NO_THROW(validate(m));
        const mesh::CompareResult r = compare_surfaces(m, m, {.samples = 5'000});
        EXPECT_EQ(r.hausdorff, 0.0) << "mesh " << k << " with " << unused << " unused vertices";
        EXPECT_EQ(r.mean_distance, 0.0) << "mesh " << k;
        EXPECT_EQ(r.a_to_b.unused_vertices, unused);
        EXPECT_EQ(r.b_to_a.unused_vertices, unused);
        EXPECT_EQ(r.a_to_b.samples, used + 5'000) << "the vertices the faces use, and the area";
    }
}

TEST(Metrics, HausdorffOfAShiftedSphereIsTheShift)
{
    const TriMesh a = test::icosphere(4);
    TriMesh b = a;
    const float shift = 0.1f;
    for (Vec3f& p : b.positions)
        p.x() += shift;
    const mesh::CompareResult r = compare_surfaces(a, b, {.samples = 50'000});
    // The farthest points lie on the x axis, at exactly the shift; the tessellation (edges ~0.08)
    // bends that by well under a tenth of it.
    EXPECT_NEAR(r.hausdorff, shift, 0.01);
    EXPECT_NEAR(r.a_to_b.max, r.b_to_a.max, 0.01); // symmetric by construction
    // The mean over the sphere of | |p - s| - 1 | for a shift s << 1 is about s/2.
    EXPECT_NEAR(r.mean_distance, shift / 2, 0.01);
    EXPECT_FALSE(r.color_error.has_value()) << "no colors, no color error";
}

TEST(Metrics, DistancesAgreeWithABruteForceSearchOverEveryFace)
{
    TriMesh surface = test::icosphere(2);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> jitter(-0.05f, 0.05f);
    for (Vec3f& p : surface.positions)
        p += Vec3f(jitter(rng), jitter(rng), jitter(rng));
    TriMesh cloud; // points all round it, inside and out: a cloud is compared at its points
    std::uniform_real_distribution<float> coord(-1.6f, 1.6f);
    for (int i = 0; i < 2000; ++i)
        cloud.positions.emplace_back(coord(rng), coord(rng), coord(rng));
    const mesh::CompareResult r = compare_surfaces(cloud, surface, {.samples = 0});
    double max = 0.0, sum = 0.0;
    for (const Vec3f& p : cloud.positions)
    {
        double best = 1e300;
        for (const Face& f : surface.faces)
            best = std::min(best, brute_triangle_distance(p.cast<double>(),
                                                          surface.positions[f[0]].cast<double>(),
                                                          surface.positions[f[1]].cast<double>(),
                                                          surface.positions[f[2]].cast<double>()));
        max = std::max(max, best);
        sum += best;
    }
    EXPECT_EQ(r.a_to_b.samples, cloud.vertex_count());
    EXPECT_NEAR(r.a_to_b.max, max, 1e-5);
    EXPECT_NEAR(r.a_to_b.mean, sum / double(cloud.vertex_count()), 1e-6);
}

TEST(Metrics, AFaceNamingAVertexTwiceIsTheSegmentBetweenItsTwoVertices)
{
    // The fuzzer's case: each mesh's one face names its first vertex twice, so its surface is
    // the segment from vertex 0 to vertex 1 (no area: the samples are the vertices). The
    // repeated corner in each of the three places (the edge of length 0 is ab, bc or ca).
    for (const Face& f : {Face{0, 0, 1}, Face{0, 1, 1}, Face{0, 1, 0}})
    {
        TriMesh a, b;
        a.positions = {{0, 0, 0}, {1, 0, 0}, {5, 0, 2}};
        b.positions = {{0, 0, 0}, {1, 0, 1}, {5, 0, 3}};
        a.faces = b.faces = {f};
        const mesh::CompareResult r = compare_surfaces(a, b);
        // Vertex 2 is used by no face: no part of either surface, counted and not compared.
        EXPECT_EQ(r.a_to_b.unused_vertices, 1u);
        EXPECT_EQ(r.b_to_a.unused_vertices, 1u);
        EXPECT_EQ(r.a_to_b.samples, 2u);
        // a's vertices to the segment (0,0,0)-(1,0,1): 0 and sqrt(1/2).
        EXPECT_NEAR(r.a_to_b.max, std::sqrt(0.5), 1e-6);
        EXPECT_NEAR(r.a_to_b.mean, std::sqrt(0.5) / 2.0, 1e-6);
        // b's vertices to the segment (0,0,0)-(1,0,0): 0 and 1.
        EXPECT_NEAR(r.b_to_a.max, 1.0, 1e-6);
        EXPECT_NEAR(r.b_to_a.mean, 0.5, 1e-6);
        EXPECT_NEAR(r.hausdorff, 1.0, 1e-6);
        // A point beyond the segment's end is as far as that end: |(5,0,2) - (1,0,1)|.
        TriMesh far;
        far.positions = {{5, 0, 2}};
        EXPECT_NEAR(compare_surfaces(far, b).a_to_b.max, std::sqrt(17.0), 1e-6);
    }
}

TEST(Metrics, ColorErrorsAgainstKnownValues)
{
    EXPECT_NEAR(color_distance({0, 0, 0}, {255, 255, 255}, ColorMetric::DeltaE76), 100.0, 1e-3);
    EXPECT_NEAR(color_distance({255, 0, 0}, {0, 0, 255}, ColorMetric::DeltaE76), 176.3, 0.1);
    EXPECT_EQ(color_distance({12, 200, 7}, {12, 200, 7}, ColorMetric::DeltaE76), 0.0);
    TriMesh red = test::icosphere(2), blue = red;
    red.colors.assign(red.vertex_count(), Rgb8{255, 0, 0});
    blue.colors.assign(blue.vertex_count(), Rgb8{0, 0, 255});
    const mesh::CompareResult r = compare_surfaces(red, blue, {.samples = 5'000});
    ASSERT_TRUE(r.color_error.has_value());
    EXPECT_NEAR(r.color_error->mean, std::sqrt(2.0) * 255.0, 1e-3);
    EXPECT_NEAR(r.color_error->p95, std::sqrt(2.0) * 255.0, 1e-3);
    EXPECT_NEAR(r.color_error_delta_e->mean, 176.3, 0.1);
}

// Half the sphere changes color: the error's 95th percentile sees it, the mean is about half.
TEST(Metrics, ColorErrorIsInterpolatedAtTheClosestPoint)
{
    const TriMesh a = colored_sphere(3);
    TriMesh b = a;
    for (std::size_t i = 0; i < b.vertex_count(); ++i)
        if (b.positions[i].x() > 0)
            b.colors[i] = {30, 220, 30};
    const mesh::CompareResult r = compare_surfaces(a, b, {.samples = 20'000});
    ASSERT_TRUE(r.color_error.has_value());
    EXPECT_GT(r.color_error->p95, 200.0);
    EXPECT_GT(r.color_error->mean, 0.35 * 268.7); // |(220,30,30)-(30,220,30)| = 268.7
    EXPECT_LT(r.color_error->mean, 0.65 * 268.7);
    EXPECT_LT(r.hausdorff, 1e-5);
}

TEST(Metrics, SameFiguresForAnySeedRunAndThreadCountAndBadInputIsNamed)
{
    const TriMesh a = colored_sphere(3);
    TriMesh b = a;
    for (Vec3f& p : b.positions)
        p *= 1.02f;
    mesh::CompareResult one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = compare_surfaces(a, b, {.samples = 10'000, .seed = 3});
    }
    two = compare_surfaces(a, b, {.samples = 10'000, .seed = 3});
    EXPECT_EQ(one.hausdorff, two.hausdorff);
    EXPECT_EQ(one.mean_distance, two.mean_distance);
    EXPECT_EQ(one.color_error->p95, two.color_error->p95);
    EXPECT_NEAR(one.hausdorff, 0.02, 0.002);
    EXPECT_THROW((void)compare_surfaces(TriMesh{}, a), InvalidInput);
    TriMesh broken = a;
    broken.faces.push_back({0, 1, 99'999});
    EXPECT_THROW((void)compare_surfaces(a, broken), InvalidInput);
}

} // namespace
} // namespace colorsurf
