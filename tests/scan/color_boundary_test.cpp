// SPDX-License-Identifier: MIT
// Color boundaries (SPEC §5, thesis 3.4.1): the metrics against the textbook formulas, the
// pair rule along lines and across them, and parameter checks.
#include "colorsurf/core/error.h"
#include "colorsurf/scan/color_boundary.h"
#include "colorsurf/synth/synth.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <limits>
#include <tbb/global_control.h>
#include <vector>

namespace colorsurf::scan
{
namespace
{

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr Rgb8 kBlack{0, 0, 0};
constexpr Rgb8 kWhite{255, 255, 255};
constexpr Rgb8 kRed{200, 30, 35};
constexpr Rgb8 kBlue{30, 60, 170};

// CIE76 ΔE computed the textbook way, independently of the library: sRGB companding with pow,
// the sRGB/D65 matrix, the tabulated D65 white (0.95047, 1, 1.08883).
std::array<double, 3> textbook_lab(Rgb8 c)
{
    auto linear = [](int v)
    {
        const double x = v / 255.0;
        return x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4);
    };
    const double r = linear(c.r), g = linear(c.g), b = linear(c.b);
    const double x = 0.4124564 * r + 0.3575761 * g + 0.1804375 * b;
    const double y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
    const double z = 0.0193339 * r + 0.1191920 * g + 0.9503041 * b;
    auto f = [](double t)
    { return t > 216.0 / 24389.0 ? std::cbrt(t) : (24389.0 / 27.0 * t + 16.0) / 116.0; };
    const double fx = f(x / 0.95047), fy = f(y / 1.0), fz = f(z / 1.08883);
    return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

double textbook_delta_e(Rgb8 a, Rgb8 b)
{
    const auto la = textbook_lab(a), lb = textbook_lab(b);
    return std::hypot(la[0] - lb[0], la[1] - lb[1], la[2] - lb[2]);
}

// One line per entry of `lines`, points along x at z = line index, the given colors.
ScanCloud make_cloud(const std::vector<std::vector<Rgb8>>& lines,
                     ScanMode mode = ScanMode::Translating)
{
    ScanCloud cloud;
    cloud.mode = mode;
    for (std::size_t k = 0; k < lines.size(); ++k)
    {
        for (std::size_t j = 0; j < lines[k].size(); ++j)
        {
            cloud.positions.emplace_back(static_cast<float>(j), 0.0f, static_cast<float>(k));
            cloud.colors.push_back(lines[k][j]);
        }
        cloud.end_line();
    }
    return cloud;
}

std::vector<Rgb8> repeat(Rgb8 color, std::size_t n)
{
    return std::vector<Rgb8>(n, color);
}

TEST(ColorDistance, L1AndL2AreTheThesisFormulas)
{
    const Rgb8 a{10, 20, 30}, b{13, 16, 30};
    EXPECT_EQ(color_distance(a, b, ColorMetric::L1), 7.0); // eq. 3.8: 3 + 4 + 0
    EXPECT_EQ(color_distance(a, b, ColorMetric::L2), 5.0); // eq. 3.7: sqrt(9 + 16)
    EXPECT_EQ(color_distance(a, a, ColorMetric::L1), 0.0);
    EXPECT_EQ(color_distance(a, a, ColorMetric::L2), 0.0);
    EXPECT_EQ(color_distance(kBlack, kWhite, ColorMetric::L1), 765.0);
    EXPECT_NEAR(color_distance(kBlack, kWhite, ColorMetric::L2), std::sqrt(3.0) * 255.0, 1e-9);
}

TEST(ColorDistance, DeltaE76OfWhiteAndBlackIs100)
{
    EXPECT_NEAR(color_distance(kWhite, kBlack, ColorMetric::DeltaE76), 100.0, 1e-3);
    EXPECT_EQ(color_distance(kRed, kRed, ColorMetric::DeltaE76), 0.0);
    const auto white = to_lab(kWhite);
    EXPECT_NEAR(white[0], 100.0, 1e-3);
    EXPECT_NEAR(white[1], 0.0, 1e-3);
    EXPECT_NEAR(white[2], 0.0, 1e-3);
    const auto black = to_lab(kBlack);
    EXPECT_NEAR(black[0], 0.0, 1e-6);
}

TEST(ColorDistance, DeltaE76MatchesTheTextbookFormula)
{
    const std::array<std::array<Rgb8, 2>, 5> pairs{{{kRed, kBlue},
                                                    {Rgb8{255, 0, 0}, Rgb8{0, 255, 0}},
                                                    {Rgb8{240, 228, 196}, Rgb8{235, 235, 230}},
                                                    {Rgb8{1, 2, 3}, Rgb8{9, 5, 2}},
                                                    {Rgb8{128, 128, 128}, kWhite}}};
    for (const auto& [a, b] : pairs)
        EXPECT_NEAR(color_distance(a, b, ColorMetric::DeltaE76), textbook_delta_e(a, b), 0.01)
            << int(a.r) << "," << int(a.g) << "," << int(a.b) << " vs " << int(b.r) << ","
            << int(b.g) << "," << int(b.b);
    // Pure red: L* 53.24, a* 80.09, b* 67.20 (the published values)
    const auto red = to_lab(Rgb8{255, 0, 0});
    EXPECT_NEAR(red[0], 53.24, 0.01);
    EXPECT_NEAR(red[1], 80.09, 0.01);
    EXPECT_NEAR(red[2], 67.20, 0.01);
}

TEST(DefaultThreshold, IsThePerMetricDefault)
{
    EXPECT_EQ(default_threshold(ColorMetric::L1), 75.0);
    EXPECT_EQ(default_threshold(ColorMetric::L2), 45.0);
    EXPECT_EQ(default_threshold(ColorMetric::DeltaE76), 20.0);
}

TEST(ColorBoundaries, MarksBothPointsOfAnAdjacentPairAboveTau)
{
    // L1 steps along the line: 30, 90, 0, 76, 75
    const ScanCloud cloud = make_cloud({{Rgb8{0, 0, 0}, Rgb8{10, 10, 10}, Rgb8{40, 40, 40},
                                         Rgb8{40, 40, 40}, Rgb8{40, 40, 116}, Rgb8{40, 40, 41}}});
    const Mask mask = color_boundaries(cloud);
    EXPECT_EQ(mask, (Mask{0, 1, 1, 1, 1, 0})); // 75 is not > 75
}

TEST(ColorBoundaries, ThresholdAndMetricAreHonoured)
{
    const ScanCloud cloud = make_cloud({{Rgb8{0, 0, 0}, Rgb8{30, 30, 0}, Rgb8{30, 30, 0}}});
    // L1 = 60, L2 = 42.4
    EXPECT_EQ(color_boundaries(cloud, {.threshold = 59}), (Mask{1, 1, 0}));
    EXPECT_EQ(color_boundaries(cloud, {.threshold = 60}), (Mask{0, 0, 0}));
    EXPECT_EQ(color_boundaries(cloud, {.metric = ColorMetric::L2}), (Mask{0, 0, 0})); // tau 45
    EXPECT_EQ(color_boundaries(cloud, {.metric = ColorMetric::L2, .threshold = 42}),
              (Mask{1, 1, 0}));
    const double de = color_distance(Rgb8{0, 0, 0}, Rgb8{30, 30, 0}, ColorMetric::DeltaE76);
    EXPECT_EQ(color_boundaries(cloud, {.metric = ColorMetric::DeltaE76, .threshold = de - 0.01}),
              (Mask{1, 1, 0}));
    EXPECT_EQ(color_boundaries(cloud, {.metric = ColorMetric::DeltaE76, .threshold = de + 0.01}),
              (Mask{0, 0, 0}));
}

TEST(ColorBoundaries, NothingWhenDisabledOrWithoutColors)
{
    ScanCloud cloud = make_cloud({{kBlack, kWhite, kBlack}});
    EXPECT_EQ(color_boundaries(cloud, {.enabled = false}), (Mask{0, 0, 0}));
    cloud.colors.clear();
    EXPECT_EQ(color_boundaries(cloud), (Mask{0, 0, 0}));
    EXPECT_TRUE(color_boundaries(ScanCloud{}).empty());
}

TEST(ColorBoundaries, NeverPairsTheEndOfOneLineWithTheStartOfTheNext)
{
    const ScanCloud cloud = make_cloud({repeat(kBlack, 3), repeat(kWhite, 3)});
    EXPECT_EQ(color_boundaries(cloud), Mask(6, 0));
}

TEST(ColorBoundaries, AcrossLinesFindsABoundaryThatLiesBetweenLinesOnly)
{
    // Every line is one color, so no boundary lies along a line; lines 0-1 are red, 2-3 blue.
    const ScanCloud cloud =
        make_cloud({repeat(kRed, 5), repeat(kRed, 5), repeat(kBlue, 5), repeat(kBlue, 5)});
    EXPECT_EQ(color_boundaries(cloud), Mask(20, 0));
    const Mask mask = color_boundaries(cloud, {.across_lines = true});
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const bool expected = i >= 5 && i < 15; // lines 1 and 2
        EXPECT_EQ(mask[i] != 0, expected) << "point " << i;
    }
}

TEST(ColorBoundaries, AcrossLinesPairsPointsOfDifferentlySizedLines)
{
    // Line 1 has half line 0's points; its second half is blue. Proportional matching pairs
    // line 0's second half with it, and both sides of every differing pair are marked.
    std::vector<Rgb8> half = repeat(kRed, 3);
    half.insert(half.end(), 3, kBlue);
    const ScanCloud cloud = make_cloud({repeat(kRed, 12), half});
    const Mask mask = color_boundaries(cloud, {.across_lines = true});
    std::size_t marked_line0 = 0;
    for (std::size_t i = 0; i < 12; ++i)
    {
        marked_line0 += mask[i];
        if (i < 5)
        {
            EXPECT_EQ(mask[i], 0) << "point " << i; // matched with red points of line 1
        }
    }
    EXPECT_GE(marked_line0, 5u);
    for (std::size_t i = 12; i < 18; ++i)
        EXPECT_EQ(mask[i] != 0, i >= 14) << "point " << i; // 14 | 15 is also a boundary along
}

TEST(ColorBoundaries, AcrossLinesMatchesBySampleIndex)
{
    // The color is a function of the sample slot (red below slot 3, blue from it); line 0 has
    // slots 0..5, line 1 slots 0..11. Matching by slot pairs equal colors only; matching by
    // proportional position pairs line 0's slot 1 with line 1's slot 3 and so on.
    auto color_at = [](std::size_t slot) { return slot < 3 ? kRed : kBlue; };
    std::vector<Rgb8> line0, line1;
    for (std::size_t slot = 0; slot < 6; ++slot)
        line0.push_back(color_at(slot));
    for (std::size_t slot = 0; slot < 12; ++slot)
        line1.push_back(color_at(slot));
    ScanCloud cloud = make_cloud({line0, line1});
    for (std::uint32_t slot = 0; slot < 6; ++slot)
        cloud.sample_index.push_back(slot);
    for (std::uint32_t slot = 0; slot < 12; ++slot)
        cloud.sample_index.push_back(slot);
    Mask along(18, 0);
    along[2] = along[3] = along[6 + 2] = along[6 + 3] = 1;
    EXPECT_EQ(color_boundaries(cloud), along);
    EXPECT_EQ(color_boundaries(cloud, {.across_lines = true}), along);
    cloud.sample_index.clear();
    const Mask proportional = color_boundaries(cloud, {.across_lines = true});
    EXPECT_EQ(proportional[1], 1);     // paired with line 1's blue slot 3
    EXPECT_EQ(proportional[6 + 4], 1); // blue, paired with line 0's red slot 2
    // Out-of-order indices cannot be merged and fall back to the proportional pairing.
    for (std::uint32_t slot = 0; slot < 6; ++slot)
        cloud.sample_index.push_back(5 - slot);
    for (std::uint32_t slot = 0; slot < 12; ++slot)
        cloud.sample_index.push_back(slot);
    EXPECT_EQ(color_boundaries(cloud, {.across_lines = true}), proportional);
}

TEST(ColorBoundaries, AcrossLinesClosesRotatingScans)
{
    const std::vector<std::vector<Rgb8>> lines{repeat(kRed, 4), repeat(kRed, 4), repeat(kRed, 4),
                                               repeat(kBlue, 4)};
    const Mask open = color_boundaries(make_cloud(lines), {.across_lines = true});
    const Mask closed =
        color_boundaries(make_cloud(lines, ScanMode::Rotating), {.across_lines = true});
    for (std::size_t i = 0; i < 16; ++i)
    {
        EXPECT_EQ(open[i] != 0, i >= 8) << "point " << i;            // lines 2 and 3
        EXPECT_EQ(closed[i] != 0, i < 4 || i >= 8) << "point " << i; // and line 0, by the wrap
    }
}

TEST(ColorBoundaries, EveryMarkedPointOfASynthVaseHasADifferingNeighbour)
{
    for (const ScanMode mode : {ScanMode::Translating, ScanMode::Rotating})
    {
        const ScanCloud cloud = synth::synthesize({.object = synth::SynthObject::Vase,
                                                   .mode = mode,
                                                   .lines = 40,
                                                   .points_per_line = 200})
                                    .cloud;
        const Mask mask = color_boundaries(cloud);
        std::size_t marked = 0;
        for (std::size_t k = 0; k < cloud.line_count(); ++k)
        {
            const auto [b, e] = cloud.line_range(k);
            for (std::size_t i = b; i < e; ++i)
            {
                const bool prev = i > b && color_distance(cloud.colors[i], cloud.colors[i - 1],
                                                          ColorMetric::L1) > 75;
                const bool next = i + 1 < e && color_distance(cloud.colors[i], cloud.colors[i + 1],
                                                              ColorMetric::L1) > 75;
                EXPECT_EQ(mask[i] != 0, prev || next) << "point " << i;
                marked += mask[i];
            }
        }
        EXPECT_GT(marked, cloud.line_count()) << "stripes and band are boundaries";
    }
}

TEST(ColorBoundaries, SameMaskForOneAndTwoThreads)
{
    const ScanCloud cloud =
        synth::synthesize({.object = synth::SynthObject::Vase, .lines = 120}).cloud;
    for (const ColorMetric metric : {ColorMetric::L1, ColorMetric::DeltaE76})
    {
        const ColorBoundaryParams params{.metric = metric, .across_lines = true};
        Mask one, two;
        {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
            one = color_boundaries(cloud, params);
        }
        {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
            two = color_boundaries(cloud, params);
        }
        EXPECT_EQ(one, two);
    }
}

TEST(ColorBoundaries, InvalidThresholdThrowsNamingTheField)
{
    const ScanCloud cloud = make_cloud({{kRed, kBlue}});
    for (const double bad :
         {-1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()})
        EXPECT_THAT([&] { (void)color_boundaries(cloud, {.threshold = bad}); },
                    ThrowsMessage<InvalidInput>(HasSubstr("ColorBoundaryParams.threshold")));
    EXPECT_THAT([&] { (void)color_boundaries(cloud, {.threshold = -2.5}); },
                ThrowsMessage<InvalidInput>(HasSubstr("got -2.5")));
    EXPECT_THAT([&] { (void)color_boundaries(cloud, {.metric = static_cast<ColorMetric>(7)}); },
                ThrowsMessage<InvalidInput>(HasSubstr("ColorBoundaryParams.metric")));
}

TEST(ColorBoundaries, InvalidCloudThrows)
{
    ScanCloud cloud = make_cloud({{kRed, kBlue}});
    cloud.colors.pop_back();
    EXPECT_THROW((void)color_boundaries(cloud), InvalidInput);
}

} // namespace
} // namespace colorsurf::scan
