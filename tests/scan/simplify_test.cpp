// SPDX-License-Identifier: MIT
// Scan-line simplification (SPEC §5, thesis 3.3-3.4): the promise of each simplifier, checked as
// a property on synthetic scans, and the thesis' claim (Table 3.2, Fig 6.9) that keeping the
// color boundary gives a smaller color error at a similar point count.
#include "colorsurf/core/error.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/spacing.h"
#include "colorsurf/scan/color_boundary.h"
#include "colorsurf/scan/simplify.h"
#include "colorsurf/synth/synth.h"
#include "support/test_util.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <string_view>
#include <tbb/global_control.h>
#include <tuple>
#include <utility>
#include <vector>

namespace colorsurf::scan
{
namespace
{

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

Vec3d at(const ScanCloud& cloud, std::size_t i)
{
    return cloud.positions[i].cast<double>();
}

double distance_to_segment(const Vec3d& p, const Vec3d& a, const Vec3d& b)
{
    const Vec3d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (p - (a + t * ab)).norm();
}

double distance_to_polyline(const Vec3d& p, const std::vector<Vec3d>& polyline)
{
    if (polyline.size() == 1)
        return (p - polyline[0]).norm();
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i + 1 < polyline.size(); ++i)
        best = std::min(best, distance_to_segment(p, polyline[i], polyline[i + 1]));
    return best;
}

std::vector<Vec3d> kept_polyline(const ScanCloud& cloud, const Keep& keep, std::size_t line)
{
    std::vector<Vec3d> out;
    const auto [b, e] = cloud.line_range(line);
    for (std::size_t i = b; i < e; ++i)
        if (keep[i])
            out.push_back(at(cloud, i));
    return out;
}

template <class Flags>
std::size_t count(const Flags& mask)
{
    return static_cast<std::size_t>(
        std::count_if(mask.begin(), mask.end(), [](std::uint8_t f) { return f != 0; }));
}

ScanCloud vase(ScanMode mode, double noise = 0.0, std::uint32_t lines = 40,
               std::uint32_t points = 300)
{
    return synth::synthesize({.object = synth::SynthObject::Vase,
                              .mode = mode,
                              .lines = lines,
                              .points_per_line = points,
                              .noise = noise})
        .cloud;
}

// The spec's chord rule written the slow, obvious way: from each anchor, extend while every
// point between lies within S of the chord, checking all of them every time. `forced` points
// (the color boundaries) are kept.
Keep naive_chord(const ScanCloud& cloud, const Mask& boundary, double s)
{
    Keep keep(boundary);
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [b, e] = cloud.line_range(k);
        if (b == e)
            continue;
        keep[b] = keep[e - 1] = 1;
        std::size_t a = b;
        while (a < e - 1)
        {
            std::size_t forced = a + 1;
            while (!keep[forced])
                ++forced;
            auto good = [&](std::size_t q)
            {
                for (std::size_t i = a + 1; i < q; ++i)
                    if (distance_to_segment(at(cloud, i), at(cloud, a), at(cloud, q)) > s)
                        return false;
                return true;
            };
            std::size_t end = a + 1;
            while (end < forced && good(end + 1))
                ++end;
            keep[end] = 1;
            a = end;
        }
    }
    return keep;
}

// For each removed point, the distance to the segment of the two kept points that bracket it
// (the chord it was removed under); the maximum over the cloud.
double max_bracketed_distance(const ScanCloud& cloud, const Keep& keep)
{
    double worst = 0.0;
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [b, e] = cloud.line_range(k);
        std::size_t prev = b;
        for (std::size_t i = b + 1; i < e; ++i)
        {
            if (!keep[i])
                continue;
            for (std::size_t j = prev + 1; j < i; ++j)
                worst = std::max(worst,
                                 distance_to_segment(at(cloud, j), at(cloud, prev), at(cloud, i)));
            prev = i;
        }
    }
    return worst;
}

// SPEC §5 color error, until meshes exist: for each original point, the Euclidean RGB error
// (eq. 3.7) between its color and the color interpolated linearly, by arc length along its
// line, between the two kept points that bracket it. The mean over all points.
double mean_color_error(const ScanCloud& cloud, const Keep& keep)
{
    double sum = 0.0;
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [b, e] = cloud.line_range(k);
        std::vector<double> arc(e - b, 0.0);
        for (std::size_t i = b + 1; i < e; ++i)
            arc[i - b] = arc[i - b - 1] + (at(cloud, i) - at(cloud, i - 1)).norm();
        std::size_t prev = b;
        for (std::size_t i = b + 1; i < e; ++i)
        {
            if (!keep[i])
                continue;
            const Rgb8 ca = cloud.colors[prev], cb = cloud.colors[i];
            const double span = arc[i - b] - arc[prev - b];
            for (std::size_t j = prev + 1; j < i; ++j)
            {
                const double t = span > 0.0 ? (arc[j - b] - arc[prev - b]) / span : 0.5;
                const Rgb8 c = cloud.colors[j];
                const double dr = c.r - (ca.r + t * (cb.r - ca.r));
                const double dg = c.g - (ca.g + t * (cb.g - ca.g));
                const double db = c.b - (ca.b + t * (cb.b - ca.b));
                sum += std::sqrt(dr * dr + dg * dg + db * db);
            }
            prev = i;
        }
    }
    return sum / static_cast<double>(cloud.size());
}

// Points along x at spacing 1 (z = 0), y from `depth`, colors from `color`; skips the x in
// `gap` (a half-open range of sample numbers) to leave a hole in the line.
ScanCloud translating_line(std::size_t samples, const std::function<double(double)>& depth,
                           const std::function<Rgb8(double)>& color,
                           std::pair<std::size_t, std::size_t> gap = {0, 0})
{
    ScanCloud cloud;
    cloud.mode = ScanMode::Translating;
    for (std::size_t j = 0; j < samples; ++j)
    {
        if (j >= gap.first && j < gap.second)
            continue;
        const double x = static_cast<double>(j);
        cloud.positions.emplace_back(static_cast<float>(x), static_cast<float>(depth(x)), 0.0f);
        cloud.colors.push_back(color(x));
        cloud.sample_index.push_back(static_cast<std::uint32_t>(j));
    }
    cloud.end_line();
    return cloud;
}

// ---- factor ------------------------------------------------------------------------------

TEST(SimplifyFactor, KeepsEndsEveryNthAndColorBoundaries)
{
    ScanCloud cloud = translating_line(
        23, [](double) { return 0.0; },
        [](double x) {
            return x < 7.5 ? Rgb8{200, 30, 35} : Rgb8{30, 60, 170};
        });
    const Keep keep = simplify_factor(cloud, {.n = 5});
    Keep expected(23, 0);
    for (const std::size_t i : {0, 5, 10, 15, 20, 22, 7, 8})
        expected[i] = 1;
    EXPECT_EQ(keep, expected);
    // Without the color boundary only the sampling remains.
    expected[7] = expected[8] = 0;
    EXPECT_EQ(simplify_factor(cloud, {.n = 5, .color = {.enabled = false}}), expected);
    cloud.colors.clear();
    EXPECT_EQ(simplify_factor(cloud, {.n = 5}), expected);
}

TEST(SimplifyFactor, EveryLineOfASynthScan)
{
    for (const ScanMode mode : test::kScanModes)
    {
        const ScanCloud cloud = vase(mode);
        const Mask boundary = color_boundaries(cloud);
        const Keep keep = simplify_factor(cloud, {.n = 4});
        for (std::size_t k = 0; k < cloud.line_count(); ++k)
        {
            const auto [b, e] = cloud.line_range(k);
            for (std::size_t i = b; i < e; ++i)
            {
                const bool expected = (i - b) % 4 == 0 || i == e - 1 || boundary[i];
                ASSERT_EQ(keep[i] != 0, expected) << "line " << k << " point " << i;
            }
        }
    }
}

// ---- spatial -----------------------------------------------------------------------------

TEST(SimplifySpatial, KeptPointsAreAtLeastDApartAndRemovedOnesWithinD)
{
    for (const ScanMode mode : test::kScanModes)
    {
        const ScanCloud cloud = vase(mode, 0.05);
        const Mask boundary = color_boundaries(cloud);
        const double d = 3.0 * median_spacing(cloud);
        const Keep keep = simplify_spatial(cloud, {.distance = d});
        EXPECT_EQ(keep, simplify_spatial(cloud)) << "0 = 3 s";
        std::size_t removed = 0;
        for (std::size_t k = 0; k < cloud.line_count(); ++k)
        {
            const auto [b, e] = cloud.line_range(k);
            ASSERT_TRUE(keep[b] && keep[e - 1]);
            std::size_t last = b;
            for (std::size_t i = b + 1; i < e; ++i)
            {
                const double dist = (at(cloud, i) - at(cloud, last)).norm();
                if (!keep[i])
                {
                    ++removed;
                    EXPECT_LT(dist, d) << "removed point " << i;
                    continue;
                }
                const bool forced = boundary[i] || i == e - 1;
                if (!forced)
                {
                    EXPECT_GE(dist, d) << "kept point " << i;
                }
                last = i;
            }
        }
        EXPECT_GT(removed, cloud.size() / 2);
    }
}

// ---- height decision ---------------------------------------------------------------------

TEST(SimplifyHeight, StepsOfTAlongTheChordAndSyntheticPointsInGaps)
{
    // x = 0..99 at spacing 1 with a hole from x = 30 to 59; T = 3.
    const ScanCloud cloud = translating_line(
        100, [](double x) { return 5.0 * std::sin(0.05 * x); },
        [](double x) {
            return Rgb8{static_cast<std::uint8_t>(x * 2.5), 100,
                        static_cast<std::uint8_t>(250 - x * 2.5)};
        },
        {30, 60});
    const double step = 3.0;
    const HeightResult result = simplify_height(cloud, {.step = step});
    const ScanCloud& out = result.cloud;
    ASSERT_EQ(out.line_count(), 1u);
    ASSERT_EQ(result.synthetic.size(), out.size());
    ASSERT_EQ(out.colors.size(), out.size());
    ASSERT_EQ(out.sample_index.size(), out.size());
    EXPECT_EQ(out.positions.front(), cloud.positions.front());
    EXPECT_EQ(out.positions.back(), cloud.positions.back());

    // The chord runs from (0, y0) to (99, y99); x here is the projection on it.
    const Vec3d first = at(cloud, 0), dir = (at(cloud, cloud.size() - 1) - first).normalized();
    auto x_of = [&](const Vec3f& p) { return (p.cast<double>() - first).dot(dir); };
    const double gap_begin = x_of(cloud.positions[29]), gap_end = x_of(cloud.positions[30]);
    std::size_t synthetic = 0;
    for (std::size_t i = 0; i < out.size(); ++i)
    {
        const double x = x_of(out.positions[i]);
        const bool in_gap = x > gap_begin + 1e-6 && x < gap_end - 1e-6;
        EXPECT_EQ(result.synthetic[i] != 0, in_gap) << "point " << i << " at x " << x;
        if (!result.synthetic[i])
            continue;
        ++synthetic;
        // Interpolated on the segment across the gap: position, color and nearest sample.
        const double t = (x - gap_begin) / (gap_end - gap_begin);
        const Vec3d expected = at(cloud, 29) + t * (at(cloud, 30) - at(cloud, 29));
        EXPECT_LT((out.positions[i].cast<double>() - expected).norm(), 1e-4);
        const Rgb8 a = cloud.colors[29], b = cloud.colors[30];
        EXPECT_NEAR(out.colors[i].r, a.r + t * (b.r - a.r), 0.5 + 1e-9);
        EXPECT_NEAR(out.colors[i].b, a.b + t * (b.b - a.b), 0.5 + 1e-9);
        EXPECT_EQ(out.sample_index[i], t < 0.5 ? 29u : 60u);
    }
    EXPECT_GE(synthetic, 8u); // a hole of 31 with steps of 3 and nothing within 2T
    for (std::size_t i = 1; i < out.size(); ++i)
    {
        const double x0 = x_of(out.positions[i - 1]), x1 = x_of(out.positions[i]);
        const double dx = x1 - x0;
        EXPECT_GT(dx, 0.0) << "point " << i;
        EXPECT_LE(dx, 2.0 * step + 1e-4) << "point " << i;
        if (result.synthetic[i])
        {
            EXPECT_NEAR(dx, step, 1e-4) << "point " << i; // inserted T after its predecessor
        }
        else if (i + 1 < out.size() && !(x1 > gap_begin - 2.0 * step && x0 < gap_end))
        {
            // Samples lie about 1 apart along the chord (it is tilted against x), so the
            // nearest to x + T is about 1/2 off at most. Steps near the hole and the last step
            // may be shorter: the line's end and the hole's near edge are not skipped.
            EXPECT_NEAR(dx, step, 0.6) << "point " << i;
        }
    }
}

// Issue 27: a step far finer than the spacing filled every gap between samples (1,800 points
// "simplified" into 2,952,900) or never ended; a simplifier never returns more points than it
// was given, and a step below what the coordinates resolve is refused.
TEST(SimplifyHeight, NeverMorePointsThanGivenAndNoStepFinerThanTheCoordinates)
{
    const ScanCloud cloud = translating_line(
        100, [](double x) { return 5.0 * std::sin(0.05 * x); },
        [](double) {
            return Rgb8{100, 100, 100};
        },
        {30, 60});
    for (const double step : {1e-3, 0.1, 0.9, 3.0, 40.0})
    {
        const HeightResult r = simplify_height(cloud, {.step = step});
        EXPECT_LE(r.cloud.size(), cloud.size()) << "step " << step;
        EXPECT_EQ(r.cloud.positions.back(), cloud.positions.back()) << "step " << step;
    }
    const double finest = finest_step(cloud);
    ASSERT_GT(finest, 0.0);
    EXPECT_THAT([&] { (void)simplify_height(cloud, {.step = 0.5 * finest}); },
                testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("HeightParams.step")));
}

TEST(SimplifyHeight, KeepsColorBoundariesAndEveryChannel)
{
    for (const ScanMode mode : test::kScanModes)
    {
        ScanCloud cloud = vase(mode, 0.02);
        cloud.intensity.resize(cloud.size());
        cloud.normals.resize(cloud.size());
        for (std::size_t i = 0; i < cloud.size(); ++i)
        {
            cloud.intensity[i] = static_cast<float>(i % 97);
            cloud.normals[i] = Vec3f(1.0f, static_cast<float>(i % 5), 0.0f).normalized();
        }
        const Mask boundary = color_boundaries(cloud);
        const HeightResult result = simplify_height(cloud);
        const ScanCloud& out = result.cloud;
        EXPECT_NO_THROW(validate(out));
        EXPECT_EQ(out.line_count(), cloud.line_count());
        EXPECT_EQ(out.mode, cloud.mode);
        ASSERT_EQ(out.intensity.size(), out.size());
        ASSERT_EQ(out.normals.size(), out.size());
        ASSERT_EQ(out.sample_index.size(), out.size());
        EXPECT_LT(out.size(), cloud.size() / 2);
        for (const auto& n : out.normals)
            EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
        // Every boundary point and both line ends are in the output, as real points, in order.
        for (std::size_t k = 0; k < cloud.line_count(); ++k)
        {
            const auto [b, e] = cloud.line_range(k);
            const auto [ob, oe] = out.line_range(k);
            std::size_t o = ob;
            for (std::size_t i = b; i < e; ++i)
            {
                if (!(boundary[i] || i == b || i == e - 1))
                    continue;
                while (o < oe && !(out.positions[o] == cloud.positions[i] && !result.synthetic[o]))
                    ++o;
                ASSERT_LT(o, oe) << "line " << k << " lost point " << i;
                EXPECT_EQ(out.colors[o], cloud.colors[i]);
                EXPECT_EQ(out.intensity[o], cloud.intensity[i]);
            }
        }
    }
}

// ---- chord -------------------------------------------------------------------------------

TEST(SimplifyChord, RemovedPointsLieWithinToleranceOfTheKeptPolyline)
{
    for (const ScanMode mode : test::kScanModes)
        for (const double tolerance : {0.05, 0.2, 1.0})
        {
            const ScanCloud cloud = vase(mode, 0.03);
            const ChordParams params{.tolerance = tolerance};
            const Keep keep = simplify_chord(cloud, params);
            ASSERT_EQ(keep.size(), cloud.size());
            std::size_t removed = 0;
            for (std::size_t k = 0; k < cloud.line_count(); ++k)
            {
                const auto [b, e] = cloud.line_range(k);
                ASSERT_TRUE(keep[b] && keep[e - 1]);
                const auto polyline = kept_polyline(cloud, keep, k);
                for (std::size_t i = b; i < e; ++i)
                    if (!keep[i])
                    {
                        ++removed;
                        ASSERT_LE(distance_to_polyline(at(cloud, i), polyline), tolerance)
                            << "line " << k << " point " << i;
                    }
            }
            // ... and even within S of the very chord it was removed under.
            EXPECT_LE(max_bracketed_distance(cloud, keep), tolerance);
            EXPECT_GT(removed, 0u);
        }
}

TEST(SimplifyChord, IsExactlyTheGreedyChordOfTheSpec)
{
    // The fast test (a bound, checked exactly only when it fails) must change nothing.
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, 0.02);
    ScanCloud helix; // not planar, so the bound works in 3D
    for (int line = 0; line < 3; ++line)
    {
        for (int j = 0; j < 2000; ++j)
        {
            const double t = 0.01 * j;
            helix.positions.emplace_back(static_cast<float>(std::cos(t) + noise(rng)),
                                         static_cast<float>(std::sin(t) + noise(rng)),
                                         static_cast<float>(0.3 * t + line + noise(rng)));
        }
        helix.end_line();
    }
    std::vector<ScanCloud> clouds{vase(ScanMode::Translating, 0.03), vase(ScanMode::Rotating, 0.0),
                                  helix,
                                  synth::synthesize({.object = synth::SynthObject::Box,
                                                     .mode = ScanMode::Translating,
                                                     .lines = 20,
                                                     .noise = 0.02})
                                      .cloud};
    for (std::size_t c = 0; c < clouds.size(); ++c)
        for (const double tolerance : {0.01, 0.1, 0.5})
        {
            const ScanCloud& cloud = clouds[c];
            const Mask forced = color_boundaries(cloud);
            const Keep keep = simplify_chord(cloud, {.tolerance = tolerance});
            // The library shaves S by 1e-9 (simplify.h); so does the reference, so that the
            // two can only differ by rounding a distance that sits right at S.
            EXPECT_EQ(keep, naive_chord(cloud, forced, tolerance * (1.0 - 1e-9)))
                << "cloud " << c << " S " << tolerance;
        }
}

TEST(SimplifyChord, KeepsEveryColorBoundaryPointAndStillTheGuarantee)
{
    for (const ScanMode mode : test::kScanModes)
    {
        const ScanCloud cloud = vase(mode, 0.02);
        const Mask boundary = color_boundaries(cloud);
        ASSERT_GT(count(boundary), 0u);
        const Keep keep = simplify_chord(cloud, {.tolerance = 0.5});
        for (std::size_t i = 0; i < cloud.size(); ++i)
            if (boundary[i])
            {
                ASSERT_TRUE(keep[i]) << "boundary point " << i;
            }
        EXPECT_LE(max_bracketed_distance(cloud, keep), 0.5);
        // Across lines too.
        const Mask across = color_boundaries(cloud, {.across_lines = true});
        const Keep keep_across =
            simplify_chord(cloud, {.tolerance = 0.5, .color = {.across_lines = true}});
        for (std::size_t i = 0; i < cloud.size(); ++i)
            if (across[i])
            {
                ASSERT_TRUE(keep_across[i]) << "boundary point " << i;
            }
        EXPECT_LE(max_bracketed_distance(cloud, keep_across), 0.5);
    }
}

TEST(SimplifyChord, TinyToleranceKeepsEveryPointOfANoisyLine)
{
    const ScanCloud cloud = vase(ScanMode::Rotating, 0.05, 10, 200);
    const Keep keep = simplify_chord(cloud, {.tolerance = 1e-6 * median_spacing(cloud)});
    EXPECT_EQ(count(keep), cloud.size());
}

TEST(SimplifyChord, SimplifiesASmoothLineByALot)
{
    for (const ScanMode mode : test::kScanModes)
    {
        const ScanCloud cloud = vase(mode, 0.0);
        const Keep keep = simplify_chord(cloud, {.color = {.enabled = false}}); // S = 0.5 s
        EXPECT_LT(count(keep), cloud.size() / 5) << to_string(mode);
        EXPECT_LE(max_bracketed_distance(cloud, keep), 0.5 * median_spacing(cloud));
    }
}

// Noisy random lines in 3D: a slow random turn plus noise, a repeated point now and then (a
// zero-length chord), coordinates far from 0, and a noise level that changes from line to line.
ScanCloud noisy_lines(std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    ScanCloud cloud;
    for (int line = 0; line < 12; ++line)
    {
        const double noise = 0.002 * (line % 4) * (line % 4);
        Vec3d p(1000.0 + line, -250.0, 40.0 * line);
        Vec3d dir(1.0, 0.0, 0.0);
        for (int j = 0; j < 1500; ++j)
        {
            dir = (dir + 0.05 * Vec3d(gauss(rng), gauss(rng), gauss(rng))).normalized();
            p += 0.1 * dir;
            const Vec3d q = p + noise * Vec3d(gauss(rng), gauss(rng), gauss(rng));
            cloud.positions.push_back(q.cast<float>());
            if (j % 101 == 7)
                cloud.positions.push_back(cloud.positions.back());
        }
        cloud.end_line();
    }
    return cloud;
}

TEST(SimplifyChord, PropertyOnNoisyLinesForManyTolerances)
{
    for (const std::uint64_t seed : {1u, 2u, 3u})
    {
        const ScanCloud cloud = noisy_lines(seed);
        const Mask none(cloud.size(), 0);
        for (const double tolerance : {1e-9, 0.001, 0.005, 0.02, 0.05, 0.2, 1.0, 5.0})
        {
            const Keep keep = simplify_chord(cloud, {.tolerance = tolerance});
            ASSERT_EQ(keep.size(), cloud.size());
            // The guarantee, against the polyline of kept points of each line...
            for (std::size_t k = 0; k < cloud.line_count(); ++k)
            {
                const auto [b, e] = cloud.line_range(k);
                ASSERT_TRUE(keep[b] && keep[e - 1]);
                const auto polyline = kept_polyline(cloud, keep, k);
                for (std::size_t i = b; i < e; ++i)
                    if (!keep[i])
                    {
                        ASSERT_LE(distance_to_polyline(at(cloud, i), polyline), tolerance)
                            << "seed " << seed << " S " << tolerance << " point " << i;
                    }
            }
            // ... the chord each point was removed under, and the spec's greedy rule itself.
            EXPECT_LE(max_bracketed_distance(cloud, keep), tolerance);
            EXPECT_EQ(keep, naive_chord(cloud, none, tolerance * (1.0 - 1e-9)))
                << "seed " << seed << " S " << tolerance;
        }
        // S -> 0 keeps every point but one of each repeated pair (it lies on its chord exactly).
        const Keep tiny = simplify_chord(cloud, {.tolerance = 1e-12});
        for (std::size_t i = 1; i + 1 < cloud.size(); ++i)
            if (!(cloud.positions[i] == cloud.positions[i - 1]) &&
                !(cloud.positions[i] == cloud.positions[i + 1]))
            {
                ASSERT_TRUE(tiny[i]) << "point " << i;
            }
    }
}

// ---- progress and cancellation -----------------------------------------------------------

TEST(SimplifyProgress, ReportsNonDecreasingDoneEndingAtTotalAndChangesNothing)
{
    const ScanCloud cloud = vase(ScanMode::Rotating, 0.03, 400, 500); // 200k points
    for (const int threads : {1, 2})
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        std::vector<std::pair<std::size_t, std::size_t>> calls;
        const Progress progress(
            [&](std::string_view stage, std::size_t done, std::size_t total)
            {
                EXPECT_EQ(stage, "simplify_chord");
                calls.emplace_back(done, total);
            });
        EXPECT_EQ(simplify_chord(cloud, {}, &progress), simplify_chord(cloud));
        ASSERT_GE(calls.size(), 2u);
        EXPECT_EQ(calls.front().first, 0u);
        EXPECT_EQ(calls.back().first, cloud.size());
        for (std::size_t c = 0; c < calls.size(); ++c)
        {
            EXPECT_EQ(calls[c].second, cloud.size());
            if (c > 0)
            {
                EXPECT_GE(calls[c].first, calls[c - 1].first) << "call " << c;
            }
        }
        // Every other simplifier ends its reports at its total as well.
        auto last_done_is_total = [&](auto&& run)
        {
            std::size_t done = 0, total = 1;
            const Progress p(
                [&](std::string_view, std::size_t d, std::size_t t)
                {
                    EXPECT_GE(d, done);
                    done = d;
                    total = t;
                });
            run(&p);
            return done == total;
        };
        EXPECT_TRUE(
            last_done_is_total([&](const Progress* p) { (void)simplify_factor(cloud, {}, p); }));
        EXPECT_TRUE(
            last_done_is_total([&](const Progress* p) { (void)simplify_spatial(cloud, {}, p); }));
        EXPECT_TRUE(
            last_done_is_total([&](const Progress* p) { (void)simplify_height(cloud, {}, p); }));
        EXPECT_TRUE(
            last_done_is_total([&](const Progress* p) { (void)simplify_grid(cloud, {}, p); }));
        EXPECT_TRUE(
            last_done_is_total([&](const Progress* p) { (void)downsample_voxel(cloud, {}, p); }));
    }
}

TEST(SimplifyProgress, CancelledProgressThrowsCancelled)
{
    const ScanCloud cloud = vase(ScanMode::Rotating, 0.03, 400, 500);
    Progress cancelled;
    cancelled.cancel();
    EXPECT_THROW((void)simplify_chord(cloud, {}, &cancelled), Cancelled);
    EXPECT_THROW((void)simplify_grid(cloud, {}, &cancelled), Cancelled);
    EXPECT_THROW((void)downsample_voxel(cloud, {}, &cancelled), Cancelled);
    // Cancelled while the lines run (from a task, on any thread): the exception comes out of
    // the parallel loop in the calling thread, with its type.
    for (const int threads : {1, 2})
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        Progress* self = nullptr;
        Progress midway(
            [&](std::string_view, std::size_t done, std::size_t)
            {
                if (done > 0)
                    self->cancel();
            });
        self = &midway;
        EXPECT_THROW((void)simplify_chord(cloud, {}, &midway), Cancelled) << threads;
    }
}

// ---- grid --------------------------------------------------------------------------------

// Index in `cloud` of each output point, matching output line k as a subsequence of input line
// k by exact position; -1 where an output point is not an input point.
std::vector<long> match_inputs(const ScanCloud& cloud, const ScanCloud& out)
{
    std::vector<long> index(out.size(), -1);
    for (std::size_t k = 0; k < out.line_count(); ++k)
    {
        const auto [b, e] = cloud.line_range(k);
        const auto [ob, oe] = out.line_range(k);
        std::size_t i = b;
        for (std::size_t o = ob; o < oe; ++o)
        {
            std::size_t j = i;
            while (j < e && !(cloud.positions[j] == out.positions[o]))
                ++j;
            if (j < e)
            {
                index[o] = static_cast<long>(j);
                i = j + 1;
            }
        }
    }
    return index;
}

TEST(SimplifyGrid, ColorModeOutputsOnlyInputPointsWithTheirExactColors)
{
    for (const ScanMode mode : test::kScanModes)
    {
        const ScanCloud cloud = vase(mode, 0.02);
        const double cell = 4.0 * median_spacing(cloud);
        const ScanCloud out = simplify_grid(cloud); // color mode, T = 4 s
        ASSERT_EQ(out.line_count(), cloud.line_count());
        EXPECT_LT(out.size(), cloud.size() / 2);
        const auto index = match_inputs(cloud, out);
        const Mask boundary = color_boundaries(cloud);
        Mask kept(cloud.size(), 0);
        for (std::size_t o = 0; o < out.size(); ++o)
        {
            ASSERT_GE(index[o], 0) << "output point " << o << " is not an input point";
            EXPECT_EQ(out.colors[o], cloud.colors[index[o]]);
            EXPECT_EQ(out.sample_index[o], cloud.sample_index[index[o]]);
            kept[index[o]] = 1;
        }
        for (std::size_t k = 0; k < cloud.line_count(); ++k)
        {
            const auto [b, e] = cloud.line_range(k);
            EXPECT_TRUE(kept[b] && kept[e - 1]) << "line " << k;
            // No cell longer than T: consecutive kept points are T apart along the line at
            // most, unless they were neighbours already.
            double arc = 0.0;
            for (std::size_t i = b + 1; i < e; ++i)
            {
                arc += (at(cloud, i) - at(cloud, i - 1)).norm();
                if (!kept[i])
                    continue;
                const bool neighbours = kept[i - 1];
                if (!neighbours)
                {
                    EXPECT_LE(arc, cell * (1 + 1e-9)) << "line " << k << " point " << i;
                }
                arc = 0.0;
            }
        }
        for (std::size_t i = 0; i < cloud.size(); ++i)
            if (boundary[i])
            {
                ASSERT_TRUE(kept[i]) << "boundary point " << i;
            }
    }
}

TEST(SimplifyGrid, PlainModeAveragesCellsIntoNewPoints)
{
    for (const ScanMode mode : test::kScanModes)
    {
        ScanCloud cloud = vase(mode, 0.0);
        cloud.intensity.assign(cloud.size(), 0.0f);
        for (std::size_t i = 0; i < cloud.size(); ++i)
            cloud.intensity[i] = static_cast<float>(i % 10);
        const double cell = 4.0 * median_spacing(cloud);
        const ScanCloud out =
            simplify_grid(cloud, {.cell = cell, .color_mode = false, .color = {.enabled = false}});
        ASSERT_EQ(out.line_count(), cloud.line_count());
        EXPECT_NO_THROW(validate(out));
        ASSERT_EQ(out.intensity.size(), out.size());
        EXPECT_LT(out.size(), cloud.size() / 2);
        const std::set<std::tuple<int, int, int>> palette = [&]
        {
            std::set<std::tuple<int, int, int>> p;
            for (const Rgb8 c : cloud.colors)
                p.emplace(c.r, c.g, c.b);
            return p;
        }();
        const auto index = match_inputs(cloud, out);
        std::size_t new_points = 0, new_colors = 0, new_intensities = 0;
        for (std::size_t o = 0; o < out.size(); ++o)
        {
            new_points += index[o] < 0;
            const Rgb8 c = out.colors[o];
            new_colors += !palette.contains({c.r, c.g, c.b});
            new_intensities += out.intensity[o] != std::floor(out.intensity[o]);
        }
        EXPECT_GT(new_points, out.size() / 2) << "means, not input points";
        EXPECT_GT(new_colors, 0u) << "stripe edges average blue and cream";
        EXPECT_GT(new_intensities, 0u);
        double sum = 0.0;
        std::size_t steps = 0;
        for (std::size_t k = 0; k < out.line_count(); ++k)
        {
            const auto [b, e] = cloud.line_range(k);
            const auto [ob, oe] = out.line_range(k);
            EXPECT_EQ(out.positions[ob], cloud.positions[b]) << "first point kept, real";
            EXPECT_EQ(out.positions[oe - 1], cloud.positions[e - 1]) << "last point kept, real";
            bool smooth = true; // the bound below needs a line without holes
            for (std::size_t i = b + 1; i < e; ++i)
                smooth = smooth && (at(cloud, i) - at(cloud, i - 1)).norm() < cell;
            for (std::size_t o = ob + 1; o < oe; ++o)
            {
                const double d = (out.positions[o] - out.positions[o - 1]).norm();
                if (smooth)
                {
                    EXPECT_LE(d, 2.0 * cell) << "line " << k << " point " << o;
                }
                sum += d;
                ++steps;
            }
        }
        EXPECT_LE(sum / static_cast<double>(steps), cell) << "cells are no longer than T";
    }
}

TEST(SimplifyNewPoints, GridAndHeightCarryEveryLineBreakToThePointAfterIt)
{
    ScanCloud cloud = vase(ScanMode::Translating, 0.0);
    cloud.line_break.assign(cloud.size(), 0);
    std::set<std::tuple<float, float, float>> after_break;
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [b, e] = cloud.line_range(k);
        for (std::size_t i = b + 17; i < e; i += 41)
        {
            cloud.line_break[i] = 1;
            after_break.emplace(cloud.positions[i].x(), cloud.positions[i].y(),
                                cloud.positions[i].z());
        }
    }
    auto check = [&](const ScanCloud& out, const char* what)
    {
        EXPECT_NO_THROW(validate(out)) << what;
        ASSERT_EQ(out.line_break.size(), out.size()) << what;
        std::size_t breaks = 0;
        for (std::size_t i = 0; i < out.size(); ++i)
            if (out.line_break[i])
            {
                ++breaks;
                EXPECT_TRUE(after_break.contains(
                    {out.positions[i].x(), out.positions[i].y(), out.positions[i].z()}))
                    << what << ": point " << i << " is the real point after a break";
            }
        EXPECT_EQ(breaks, after_break.size()) << what;
    };
    check(simplify_grid(cloud, {.color_mode = true}), "grid, color mode");
    check(simplify_grid(cloud, {.color_mode = false}), "grid, plain");
    check(simplify_height(cloud).cloud, "height");
}

TEST(SimplifyGrid, ASteadilyBendingLineIsNotPeeledPointByPoint)
{
    // The curvature of y = x³ grows along x, so the largest angle of any cell sits next to its
    // right end; splitting there literally would keep every point.
    const ScanCloud cloud = translating_line(
        1000, [](double x) { return 1e-6 * x * x * x; }, [](double) { return Rgb8{}; });
    for (const bool color_mode : {true, false})
    {
        const ScanCloud out = simplify_grid(cloud, {.cell = 8.0, .color_mode = color_mode});
        EXPECT_LT(out.size(), cloud.size() / 3) << "color mode " << color_mode;
        EXPECT_GT(out.size(), cloud.size() / 16) << "cells no longer than T";
    }
}

TEST(SimplifyGrid, PlainModeWithColorBoundaryKeepsThemAsRealPoints)
{
    const ScanCloud cloud = vase(ScanMode::Translating, 0.0);
    const ScanCloud out = simplify_grid(cloud, {.color_mode = false});
    const auto index = match_inputs(cloud, out);
    const Mask boundary = color_boundaries(cloud);
    Mask kept(cloud.size(), 0);
    for (std::size_t o = 0; o < out.size(); ++o)
        if (index[o] >= 0 && out.colors[o] == cloud.colors[index[o]])
            kept[index[o]] = 1;
    for (std::size_t i = 0; i < cloud.size(); ++i)
        if (boundary[i])
        {
            ASSERT_TRUE(kept[i]) << "boundary point " << i;
        }
}

// ---- voxel -------------------------------------------------------------------------------

TEST(DownsampleVoxel, OneInputPointPerOccupiedVoxelNearestItsCentroid)
{
    const ScanCloud cloud = synth::synthesize({.object = synth::SynthObject::Sphere,
                                               .lines = 60,
                                               .points_per_line = 200,
                                               .noise = 0.05})
                                .cloud;
    const double voxel = 2.5;
    const Keep keep = downsample_voxel(cloud, {.voxel = voxel});
    ASSERT_EQ(keep.size(), cloud.size());
    // Voxels are aligned to the bounding box minimum of the stored positions.
    Eigen::Vector3f lo = cloud.positions[0];
    for (const auto& p : cloud.positions)
        lo = lo.cwiseMin(p);
    auto key = [&](std::size_t i)
    {
        const Vec3d c = (at(cloud, i) - lo.cast<double>()) / voxel;
        return std::tuple<long, long, long>(std::floor(c.x()), std::floor(c.y()),
                                            std::floor(c.z()));
    };
    std::map<std::tuple<long, long, long>, std::vector<std::size_t>> voxels;
    for (std::size_t i = 0; i < cloud.size(); ++i)
        voxels[key(i)].push_back(i);
    EXPECT_EQ(count(keep), voxels.size()) << "every occupied voxel, once";
    for (const auto& [k, members] : voxels)
    {
        Vec3d centroid = Vec3d::Zero();
        for (const std::size_t i : members)
            centroid += at(cloud, i);
        centroid /= static_cast<double>(members.size());
        std::size_t kept = 0, chosen = 0;
        for (const std::size_t i : members)
            if (keep[i])
            {
                ++kept;
                chosen = i;
            }
        ASSERT_EQ(kept, 1u);
        for (const std::size_t i : members)
            EXPECT_LE((at(cloud, chosen) - centroid).norm(),
                      (at(cloud, i) - centroid).norm() + 1e-9);
    }
    EXPECT_LT(count(keep), cloud.size() / 2);
}

TEST(DownsampleVoxel, DefaultIsThreeSpacingsAndEmptyCloudsAreFine)
{
    const ScanCloud cloud = vase(ScanMode::Rotating);
    EXPECT_EQ(downsample_voxel(cloud),
              downsample_voxel(cloud, {.voxel = 3.0 * median_spacing(cloud)}));
    EXPECT_TRUE(downsample_voxel(ScanCloud{}).empty());
    EXPECT_THAT([&] { (void)downsample_voxel(cloud, {.voxel = 1e-30}); },
                ThrowsMessage<InvalidInput>(HasSubstr("VoxelParams.voxel")));
}

// ---- all of them -------------------------------------------------------------------------

TEST(SimplifyColorBoundary, KeepsMoreBoundaryPointsAndLowerColorErrorAtTheSameCount)
{
    // SPEC §5, Table 3.2 and Fig 6.9: at a similar point count, the color-boundary restricted
    // chord keeps the boundary and so colors interpolate right; the plain chord smears them.
    for (const ScanMode mode : test::kScanModes)
    {
        const ScanCloud cloud = vase(mode, 0.02, 60, 300);
        const Mask truth = color_boundaries(cloud); // exact painted colors: the true boundary
        const std::size_t boundary_points = count(truth);
        ASSERT_GT(boundary_points, 100u);
        const double tolerance = 0.5 * median_spacing(cloud);
        const Keep with_color = simplify_chord(cloud, {.tolerance = tolerance});
        const std::size_t target = count(with_color);

        // The plain run keeps fewer points at the same S; lower S until the counts agree.
        double lo = 0.01 * tolerance, hi = tolerance;
        Keep plain;
        for (int iteration = 0; iteration < 40; ++iteration)
        {
            const double s = std::sqrt(lo * hi);
            plain = simplify_chord(cloud, {.tolerance = s, .color = {.enabled = false}});
            const double n = static_cast<double>(count(plain));
            if (std::abs(n - static_cast<double>(target)) <= 0.02 * static_cast<double>(target))
                break;
            (n > static_cast<double>(target) ? lo : hi) = s;
        }
        const double ratio = static_cast<double>(count(plain)) / static_cast<double>(target);
        ASSERT_NEAR(ratio, 1.0, 0.1) << "counts must be comparable";

        std::size_t kept_with = 0, kept_plain = 0;
        for (std::size_t i = 0; i < cloud.size(); ++i)
            if (truth[i])
            {
                kept_with += with_color[i] != 0;
                kept_plain += plain[i] != 0;
            }
        const double error_with = mean_color_error(cloud, with_color);
        const double error_plain = mean_color_error(cloud, plain);
        const std::string name(to_string(mode));
        RecordProperty(name + "_points", std::to_string(target) + " (color) vs " +
                                             std::to_string(count(plain)) + " (plain) of " +
                                             std::to_string(cloud.size()));
        RecordProperty(name + "_boundary_kept", std::to_string(kept_with) + " vs " +
                                                    std::to_string(kept_plain) + " of " +
                                                    std::to_string(boundary_points));
        RecordProperty(name + "_mean_rgb_error",
                       std::to_string(error_with) + " vs " + std::to_string(error_plain));
        EXPECT_EQ(kept_with, boundary_points);
        EXPECT_LT(static_cast<double>(kept_plain), 0.8 * static_cast<double>(boundary_points))
            << to_string(mode);
        EXPECT_LT(error_with, 0.8 * error_plain)
            << to_string(mode) << ": mean RGB error " << error_with << " vs plain " << error_plain;
    }
}

TEST(Simplify, TinyLinesKeepAllTheirPointsAndEmptyCloudsGiveEmptyResults)
{
    ScanCloud cloud;
    for (int k = 0; k < 2; ++k)
    {
        for (int j = 0; j <= k; ++j)
            cloud.positions.emplace_back(static_cast<float>(j), 0.0f, static_cast<float>(k));
        cloud.end_line();
    }
    const Keep all(cloud.size(), 1);
    EXPECT_EQ(simplify_factor(cloud, {.n = 10}), all);
    EXPECT_EQ(simplify_spatial(cloud, {.distance = 100.0}), all);
    EXPECT_EQ(simplify_chord(cloud, {.tolerance = 100.0}), all);
    EXPECT_EQ(simplify_height(cloud, {.step = 100.0}).cloud.positions, cloud.positions);
    EXPECT_EQ(simplify_grid(cloud, {.cell = 100.0}).positions, cloud.positions);
    EXPECT_EQ(simplify_grid(cloud, {.cell = 100.0, .color_mode = false}).positions,
              cloud.positions);

    const ScanCloud empty;
    EXPECT_TRUE(simplify_factor(empty).empty());
    EXPECT_TRUE(simplify_spatial(empty).empty());
    EXPECT_TRUE(simplify_chord(empty).empty());
    EXPECT_TRUE(simplify_height(empty).cloud.empty());
    EXPECT_TRUE(simplify_grid(empty).empty());
}

TEST(Simplify, DefaultsFollowTheDataScale)
{
    // Scaling by a power of two is exact in floating point, so every decision must repeat.
    const ScanCloud cloud = vase(ScanMode::Translating, 0.03, 20, 200);
    ScanCloud big = cloud;
    for (auto& p : big.positions)
        p *= 1024.0f;
    EXPECT_EQ(simplify_spatial(cloud), simplify_spatial(big));
    EXPECT_EQ(simplify_chord(cloud), simplify_chord(big));
    EXPECT_EQ(downsample_voxel(cloud), downsample_voxel(big));
    EXPECT_EQ(simplify_height(cloud).synthetic, simplify_height(big).synthetic);
    EXPECT_EQ(simplify_height(cloud).cloud.size(), simplify_height(big).cloud.size());
    EXPECT_EQ(simplify_grid(cloud).size(), simplify_grid(big).size());
    EXPECT_EQ(simplify_grid(cloud, {.color_mode = false}).line_offsets,
              simplify_grid(big, {.color_mode = false}).line_offsets);
}

TEST(Simplify, SameResultsForOneAndTwoThreads)
{
    const ScanCloud cloud = vase(ScanMode::Rotating, 0.03, 90, 300);
    auto run = [&]
    {
        return std::make_tuple(
            simplify_factor(cloud, {.n = 3}), simplify_spatial(cloud),
            simplify_chord(cloud, {.color = {.across_lines = true}}),
            simplify_height(cloud).cloud.positions, simplify_grid(cloud).positions,
            simplify_grid(cloud, {.color_mode = false}).colors, downsample_voxel(cloud));
    };
    decltype(run()) one, two;
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
        one = run();
    }
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
        two = run();
    }
    EXPECT_TRUE(one == two);
}

TEST(Simplify, InvalidParamsThrowNamingTheField)
{
    const ScanCloud cloud = vase(ScanMode::Rotating, 0.0, 4, 20);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_THAT([&] { (void)simplify_factor(cloud, {.n = 1}); },
                ThrowsMessage<InvalidInput>(HasSubstr("FactorParams.n must be >= 2, got 1")));
    EXPECT_THAT([&] { (void)simplify_spatial(cloud, {.distance = -1.0}); },
                ThrowsMessage<InvalidInput>(HasSubstr("SpatialParams.distance")));
    EXPECT_THAT([&] { (void)simplify_height(cloud, {.step = nan}); },
                ThrowsMessage<InvalidInput>(HasSubstr("HeightParams.step")));
    EXPECT_THAT([&] { (void)simplify_chord(cloud, {.tolerance = -0.5}); },
                ThrowsMessage<InvalidInput>(HasSubstr("ChordParams.tolerance must be finite and "
                                                      ">= 0 (0 = derived from the point "
                                                      "spacing), got -0.5")));
    EXPECT_THAT([&] { (void)simplify_grid(cloud, {.cell = inf}); },
                ThrowsMessage<InvalidInput>(HasSubstr("GridParams.cell")));
    EXPECT_THAT([&] { (void)downsample_voxel(cloud, {.voxel = -2.0}); },
                ThrowsMessage<InvalidInput>(HasSubstr("VoxelParams.voxel")));
    EXPECT_THAT([&] { (void)simplify_chord(cloud, {.color = {.threshold = -1.0}}); },
                ThrowsMessage<InvalidInput>(HasSubstr("ColorBoundaryParams.threshold")));
    ScanCloud broken = cloud;
    broken.line_offsets.back() += 1;
    EXPECT_THROW((void)simplify_chord(broken), InvalidInput);
    EXPECT_THROW((void)downsample_voxel(broken), InvalidInput);
}

} // namespace
} // namespace colorsurf::scan
