// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/core/spacing.h"
#include "colorsurf/scan/outliers.h"
#include "colorsurf/synth/synth.h"

#include <algorithm>
#include <chrono>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <numeric>
#include <random>
#include <tbb/global_control.h>

namespace colorsurf::scan
{
namespace
{

// A synthetic surface plus uniformly scattered far outliers in its bounding box grown by 50 %.
struct Noisy
{
    ScanCloud cloud;
    Mask outlier;
};

Noisy scattered(std::size_t outliers)
{
    Noisy n;
    n.cloud = synth::synthesize(
                  {.object = synth::SynthObject::Vase, .lines = 100, .points_per_line = 200})
                  .cloud;
    n.outlier.assign(n.cloud.size(), 0);
    const BBox box = bounding_box(n.cloud);
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-0.5, 1.5);
    for (std::size_t i = 0; i < outliers; ++i)
    {
        const Vec3d p = box.min + (box.max - box.min).cwiseProduct(Vec3d(u(rng), u(rng), u(rng)));
        n.cloud.positions.push_back(p.cast<float>());
        n.cloud.colors.push_back({0, 0, 0});
        n.cloud.sample_index.push_back(0);
        n.outlier.push_back(1);
    }
    n.cloud.line_offsets = {0, static_cast<std::uint32_t>(n.cloud.size())}; // unorganized
    return n;
}

// Hostile input (issue 11): a cloud that is mostly copies of one point. Each copy's neighbours
// are the other copies, so a scan of the whole cell per point is quadratic (100k copies took
// 41 s in remove_statistical_outliers, 1M copies over 90 s in median_nearest_distance).
TEST(Duplicates, ManyCopiesOfOnePointTakeLinearTime)
{
    ScanCloud cloud;
    cloud.positions.assign(300'000, Vec3f(1, 2, 3));
    for (int i = 0; i < 1000; ++i) // and a little real surface
        cloud.positions.emplace_back(float(i % 40) * 0.01f, float(i / 40) * 0.01f, 0.0f);
    cloud.end_line();
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(median_nearest_distance(cloud.positions), 0.0) << "most points have a copy";
    const OutlierResult r = remove_statistical_outliers(cloud, {.k = 8});
    EXPECT_EQ(r.keep.size(), cloud.size());
    for (std::size_t i = 0; i < 300'000; i += 997)
        EXPECT_TRUE(r.keep[i]) << "a copy is no outlier";
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Linear work is ~0.1 s here (7.6 s under clang's ASan on 2 cores); quadratic would be
    // minutes. 20 s leaves room for slow CI and sanitizers.
    EXPECT_LT(seconds, 20.0);
}

// Against brute force: points along a line and a handful of points are sparser than the
// surface the grid is sized for (two points 1 apart were reported 0.0001265 apart).
TEST(Spacing, MedianNearestDistanceMatchesBruteForceOnLinesAndTinyClouds)
{
    auto brute = [](const std::vector<Vec3f>& p)
    {
        std::vector<float> nn;
        for (std::size_t i = 0; i < p.size(); ++i)
        {
            float best = std::numeric_limits<float>::infinity();
            for (std::size_t j = 0; j < p.size(); ++j)
                if (j != i)
                    best = std::min(best, (p[j] - p[i]).norm());
            nn.push_back(best);
        }
        std::nth_element(nn.begin(), nn.begin() + nn.size() / 2, nn.end());
        return nn[nn.size() / 2];
    };
    std::vector<std::vector<Vec3f>> cases{{{0, 0, 0}, {1, 0, 0}},
                                          {{0, 0, 0}, {0, 0, 5}, {0, 0, 7}}};
    std::vector<Vec3f> line, diagonal;
    for (int i = 0; i < 500; ++i)
    {
        line.emplace_back(float(i) * 0.3f, 0.f, 0.f);
        diagonal.emplace_back(float(i), float(i), float(i) * 0.5f);
    }
    cases.push_back(line);
    cases.push_back(diagonal);
    for (const auto& c : cases)
        EXPECT_NEAR(median_nearest_distance(c), brute(c), 1e-5 * brute(c)) << c.size();
}

TEST(StatisticalOutliers, RemovesScatteredPointsAndKeepsTheSurface)
{
    const Noisy n = scattered(300);
    const auto r = remove_statistical_outliers(n.cloud, {.k = 16, .std_ratio = 2.0});
    std::size_t found = 0, lost = 0;
    for (std::size_t i = 0; i < n.cloud.size(); ++i)
    {
        found += n.outlier[i] && !r.keep[i];
        lost += !n.outlier[i] && !r.keep[i];
    }
    EXPECT_GE(found, 270u);                // >= 90 % of the scattered points
    EXPECT_LE(lost, n.cloud.size() / 200); // <= 0.5 % of the surface
    EXPECT_GT(r.threshold, r.mean_distance);
}

TEST(RadiusOutliers, RemovesIsolatedPointsAndKeepsTheSurface)
{
    const Noisy n = scattered(300);
    const auto r = remove_radius_outliers(n.cloud);
    std::size_t found = 0, lost = 0;
    for (std::size_t i = 0; i < n.cloud.size(); ++i)
    {
        found += n.outlier[i] && !r.keep[i];
        lost += !n.outlier[i] && !r.keep[i];
    }
    EXPECT_GE(found, 270u);
    EXPECT_LE(lost, n.cloud.size() / 200);
    EXPECT_GT(r.threshold, 0.0);
}

// The grid k-NN (with its k-d tree fallback) must give exactly what brute force gives.
TEST(StatisticalOutliers, AgreesWithBruteForceNeighbours)
{
    Noisy n = scattered(200);
    n.cloud = select_points(n.cloud,
                            [&]
                            {
                                Keep every_fifth(n.cloud.size(), 0);
                                for (std::size_t i = 0; i < every_fifth.size(); i += 5)
                                    every_fifth[i] = 1;
                                return every_fifth;
                            }());
    const std::uint32_t k = 8;
    const auto r = remove_statistical_outliers(n.cloud, {.k = k, .std_ratio = 1.0});
    std::vector<double> mean(n.cloud.size());
    for (std::size_t i = 0; i < n.cloud.size(); ++i)
    {
        std::vector<float> d;
        for (std::size_t j = 0; j < n.cloud.size(); ++j)
            if (j != i)
                d.push_back((n.cloud.positions[j] - n.cloud.positions[i]).norm());
        std::partial_sort(d.begin(), d.begin() + k, d.end());
        mean[i] = std::accumulate(d.begin(), d.begin() + k, 0.0) / k;
    }
    std::size_t disagree = 0;
    for (std::size_t i = 0; i < n.cloud.size(); ++i)
        // Exactly at the threshold float rounding may differ; away from it the answer may not.
        if (std::abs(mean[i] - r.threshold) > 1e-4 * r.threshold)
            disagree += (mean[i] > r.threshold) != (r.keep[i] == 0);
    EXPECT_EQ(disagree, 0u);
    EXPECT_GT(r.removed, 0u);
}

TEST(Outliers, ResultsDoNotDependOnTheThreadCount)
{
    const Noisy n = scattered(100);
    Keep a, b, c, d;
    {
        tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
        a = remove_statistical_outliers(n.cloud).keep;
        c = remove_radius_outliers(n.cloud).keep;
    }
    {
        tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
        b = remove_statistical_outliers(n.cloud).keep;
        d = remove_radius_outliers(n.cloud).keep;
    }
    EXPECT_EQ(a, b);
    EXPECT_EQ(c, d);
}

TEST(Outliers, TinyCloudsAndBadParams)
{
    ScanCloud two;
    two.positions = {Vec3f(0, 0, 0), Vec3f(1, 0, 0)};
    two.end_line();
    EXPECT_EQ(remove_statistical_outliers(two).removed, 0u);
    EXPECT_THAT(
        [&] { (void)remove_statistical_outliers(two, {.k = 0}); },
        testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("StatisticalOutlierParams.k")));
    EXPECT_THAT(
        [&] { (void)remove_radius_outliers(two, {.radius = -1}); },
        testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("RadiusOutlierParams.radius")));
}

} // namespace
} // namespace colorsurf::scan
