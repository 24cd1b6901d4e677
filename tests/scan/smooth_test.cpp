// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/scan/smooth.h"
#include "colorsurf/synth/synth.h"

#include <algorithm>
#include <cmath>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <random>
#include <vector>

namespace colorsurf::scan
{
namespace
{

double rms_error(const synth::SynthParams& params, const ScanCloud& cloud)
{
    double sum = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const double d = synth::surface_distance(params, cloud.world(i));
        sum += d * d;
    }
    return std::sqrt(sum / double(cloud.size()));
}

class SmoothLines : public testing::TestWithParam<SmoothFilter>
{
};

// SPEC §4: smoothing reduces the noise against the analytic surface, moves no end point and
// touches no color.
TEST_P(SmoothLines, ReducesNoiseAgainstTheSurfaceKeepsEndsAndColors)
{
    for (ScanMode mode : {ScanMode::Rotating, ScanMode::Translating})
    {
        const synth::SynthParams params{.object = synth::SynthObject::Sphere,
                                        .mode = mode,
                                        .lines = 60,
                                        .points_per_line = 600,
                                        .noise = 0.1,
                                        .seed = 3};
        const ScanCloud before = synth::synthesize(params).cloud;
        ScanCloud after = before;
        smooth_lines(after, {.filter = GetParam(), .window = 7, .iterations = 2});
        EXPECT_LT(rms_error(params, after), 0.75 * rms_error(params, before))
            << "mode " << to_string(mode);
        EXPECT_EQ(after.colors, before.colors);
        for (std::size_t k = 0; k < after.line_count(); ++k)
        {
            const auto [b, e] = after.line_range(k);
            EXPECT_EQ(after.positions[b], before.positions[b]);
            EXPECT_EQ(after.positions[e - 1], before.positions[e - 1]);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Filters, SmoothLines,
                         testing::Values(SmoothFilter::Median, SmoothFilter::Mean,
                                         SmoothFilter::Gaussian, SmoothFilter::BSpline));

// B-spline smoothing (thesis 4.1.3): fewer control points, smoother lines; 100 % changes
// nothing; a point repeated keeps its twin's place; a piece too short is left alone.
TEST(SmoothLinesBSpline, FewerControlPointsSmoothMoreAndAllOfThemChangeNothing)
{
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, 0.05);
    ScanCloud c;
    for (int i = 0; i < 500; ++i)
    {
        const double x = i * 0.02;
        c.positions.emplace_back(float(x), float(std::sin(x) + noise(rng)), 0.0f);
        if (i == 200)
            c.positions.push_back(c.positions.back()); // a duplicate
    }
    c.end_line();
    for (int i = 0; i < 4; ++i) // a short line: too few points for a smaller fit
        c.positions.emplace_back(float(i), float(i % 2), 1.0f);
    c.end_line();
    auto roughness = [](const ScanCloud& s)
    {
        double sum = 0;
        for (std::size_t i = 1; i + 1 < 501; ++i)
            sum += (s.positions[i - 1] - 2 * s.positions[i] + s.positions[i + 1]).norm();
        return sum;
    };
    auto truth_error = [](const ScanCloud& s)
    {
        double sum = 0;
        for (std::size_t i = 0; i < 501; ++i)
            sum += std::abs(s.positions[i].y() - std::sin(double(s.positions[i].x())));
        return sum / 501.0;
    };
    double previous = roughness(c);
    for (const double cpn : {60.0, 30.0, 10.0, 3.0})
    {
        ScanCloud s = c;
        smooth_lines(s, {.filter = SmoothFilter::BSpline, .control_points = cpn, .max_gap = 1.0});
        EXPECT_LT(roughness(s), previous) << cpn;
        previous = roughness(s);
        // Closer to the true line; at 30 % and less, by a third at least.
        EXPECT_LT(truth_error(s), (cpn > 30.0 ? 1.0 : 0.67) * truth_error(c)) << cpn;
        EXPECT_EQ(s.positions[201], s.positions[200]);
        EXPECT_EQ(s.positions.front(), c.positions.front());
        EXPECT_EQ(s.positions[500], c.positions[500]);
        for (std::size_t i = 501; i < c.size(); ++i)
            EXPECT_EQ(s.positions[i], c.positions[i]);
    }
    ScanCloud all = c;
    smooth_lines(all, {.filter = SmoothFilter::BSpline, .control_points = 100.0, .max_gap = 1.0});
    EXPECT_EQ(all.positions, c.positions);
    EXPECT_THROW(smooth_lines(all, {.filter = SmoothFilter::BSpline, .control_points = 0.0}),
                 InvalidInput);
}

TEST(SmoothLinesTaubin, AntiShrinkKeepsACircleRoundWhereGaussianShrinksIt)
{
    // A dense circle of radius 10 as one line: plain Gaussian pulls it inwards, λ|μ does not.
    ScanCloud c;
    for (int i = 0; i <= 2000; ++i)
    {
        const double t = 2 * 3.14159265358979 * i / 2000.0;
        c.positions.emplace_back(float(10 * std::cos(t)), float(10 * std::sin(t)), 0.0f);
    }
    c.end_line();
    auto mean_radius = [](const ScanCloud& s)
    {
        double r = 0;
        for (const auto& p : s.positions)
            r += p.norm();
        return r / double(s.size());
    };
    ScanCloud plain = c, taubin = c;
    smooth_lines(plain, {.window = 41, .iterations = 20, .anti_shrink = false, .max_gap = 1.0});
    smooth_lines(taubin, {.window = 41, .iterations = 20, .anti_shrink = true, .max_gap = 1.0});
    const double shrink_plain = 10 - mean_radius(plain);
    const double shrink_taubin = std::abs(10 - mean_radius(taubin));
    EXPECT_GT(shrink_plain, 1e-3);
    EXPECT_LT(shrink_taubin, 0.2 * shrink_plain);
}

TEST(SmoothLinesGaps, PiecesAcrossAGapAreSmoothedApart)
{
    // Two flat pieces at different heights with a sample gap: nothing crosses the gap.
    ScanCloud c;
    for (std::uint32_t i = 0; i < 40; ++i)
    {
        if (i >= 18 && i < 22)
            continue;
        c.positions.emplace_back(float(i), i < 20 ? 0.0f : 5.0f, 0.0f);
        c.sample_index.push_back(i);
    }
    c.end_line();
    ScanCloud s = c;
    smooth_lines(s, {.filter = SmoothFilter::Mean, .window = 9, .iterations = 3, .max_gap = 100});
    for (std::size_t i = 0; i < s.size(); ++i)
        EXPECT_FLOAT_EQ(s.positions[i].y(), c.positions[i].y()) << i;
}

TEST(SmoothLinesMedian, RemovesASpikeAndKeepsAStep)
{
    ScanCloud c;
    for (int i = 0; i < 40; ++i)
        c.positions.emplace_back(float(i), i < 20 ? 0.0f : 3.0f, 0.0f);
    c.positions[8].y() = 9.0f;
    c.end_line();
    smooth_lines(c, {.filter = SmoothFilter::Median, .window = 5, .max_gap = 100});
    EXPECT_FLOAT_EQ(c.positions[8].y(), 0.0f);
    EXPECT_FLOAT_EQ(c.positions[18].y(), 0.0f);
    EXPECT_FLOAT_EQ(c.positions[21].y(), 3.0f);
}

// The median is the middle of the sorted window, per coordinate, for every window size (3 and 5
// take a branch-free path, larger ones a selection): checked against sorting, on random values
// with many ties, near the ends too (the window shrinks to stay symmetric).
TEST(SmoothLinesMedian, IsTheMiddleOfTheSortedWindow)
{
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> value(0, 6);
    for (std::uint32_t window : {3u, 5u, 7u, 9u})
    {
        ScanCloud c;
        for (int i = 0; i < 400; ++i)
            c.positions.emplace_back(float(value(rng)), float(value(rng)),
                                     float(value(rng)) * 0.5f);
        c.end_line();
        ScanCloud s = c;
        smooth_lines(s, {.filter = SmoothFilter::Median, .window = window, .max_gap = 100});
        const std::size_t n = c.size();
        for (std::size_t i = 1; i + 1 < n; ++i)
        {
            const std::size_t h = std::min<std::size_t>({window / 2, i, n - 1 - i});
            for (int a = 0; a < 3; ++a)
            {
                std::vector<float> w;
                for (std::size_t j = i - h; j <= i + h; ++j)
                    w.push_back(c.positions[j][a]);
                std::sort(w.begin(), w.end());
                ASSERT_EQ(s.positions[i][a], w[h]) << "window " << window << " point " << i;
            }
        }
    }
}

TEST(SmoothLinesParams, OutOfRangeValuesNameTheField)
{
    ScanCloud c;
    EXPECT_THAT([&] { smooth_lines(c, {.window = 4}); },
                testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("SmoothParams.window")));
    EXPECT_THAT([&] { smooth_lines(c, {.lambda = 0.5, .mu = -0.4}); },
                testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("SmoothParams.mu")));
}

} // namespace
} // namespace colorsurf::scan
