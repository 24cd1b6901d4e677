// SPDX-License-Identifier: MIT
// The synthetic scanner is the ground truth of every other test, so these check that it is
// geometrically honest: points on the surface, lines as the scan mode defines them, spikes
// where the truth says and nowhere else.
#include "colorsurf/core/error.h"
#include "colorsurf/synth/synth.h"
#include "support/test_util.h"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace colorsurf::synth
{
namespace
{

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr std::array kObjects{SynthObject::Sphere, SynthObject::Vase, SynthObject::Box,
                              SynthObject::FlowerPot};
constexpr double kOnSurface = 1e-4; // in sizes, what the brief of the scanner promises

SynthParams small_scan(SynthObject object, ScanMode mode)
{
    SynthParams params;
    params.object = object;
    params.mode = mode;
    params.lines = 60;
    params.points_per_line = 150;
    return params;
}

std::size_t boundaries_on_line(const ScanCloud& cloud, std::size_t line)
{
    const auto [begin, end] = cloud.line_range(line);
    std::size_t count = 0;
    for (std::size_t i = begin + 1; i < end; ++i)
        count += test::color_l1(cloud.colors[i - 1], cloud.colors[i]) > 75;
    return count;
}

double angle_of(const Vec3f& p)
{
    return std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x()));
}

// Angle from a to b in [0, 2 pi).
double turn(double a, double b)
{
    const double d = std::fmod(b - a, 2.0 * std::numbers::pi);
    return d < 0.0 ? d + 2.0 * std::numbers::pi : d;
}

std::string case_name(SynthObject object, ScanMode mode)
{
    return std::string(to_string(object)) + "_" + std::string(to_string(mode));
}

class SynthScan : public ::testing::TestWithParam<std::tuple<SynthObject, ScanMode>>
{
protected:
    SynthParams params() const
    {
        return small_scan(std::get<0>(GetParam()), std::get<1>(GetParam()));
    }
};

TEST_P(SynthScan, CloudIsValidAndTruthMatchesIt)
{
    SynthParams p = params();
    p.noise = 0.05;
    p.spike_rate = 0.01;
    p.platform = true;
    p.broken_lines = 3;
    const SynthResult result = synthesize(p);
    const ScanCloud& cloud = result.cloud;
    EXPECT_NO_THROW(validate(cloud));
    ASSERT_GT(cloud.size(), 0u);
    EXPECT_EQ(cloud.mode, p.mode);
    EXPECT_EQ(cloud.origin, Vec3d::Zero());
    EXPECT_EQ(cloud.colors.size(), cloud.size());
    EXPECT_EQ(cloud.sample_index.size(), cloud.size());
    EXPECT_TRUE(cloud.normals.empty());
    EXPECT_EQ(result.truth.spike.size(), cloud.size());
    EXPECT_EQ(result.truth.platform.size(), cloud.size());
    EXPECT_EQ(result.truth.broken_lines.size(), p.broken_lines);
    EXPECT_LE(cloud.line_count(), p.lines + p.broken_lines);
    EXPECT_GT(result.truth.spacing, 0.0);
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        EXPECT_LT(begin, end) << "empty line " << k;
        for (std::size_t i = begin; i < end; ++i)
        {
            EXPECT_LT(cloud.sample_index[i], p.points_per_line);
            if (i > begin)
            {
                EXPECT_GT(cloud.sample_index[i], cloud.sample_index[i - 1]) << "point " << i;
            }
        }
    }
}

TEST_P(SynthScan, NoiseFreePointsLieOnTheSurface)
{
    for (const bool platform : {false, true})
    {
        SynthParams p = params();
        p.platform = platform;
        const SynthResult result = synthesize(p);
        ASSERT_GT(result.cloud.size(), 0u);
        double worst = 0.0;
        for (std::size_t i = 0; i < result.cloud.size(); ++i)
            worst = std::max(worst, surface_distance(p, result.cloud.world(i)));
        EXPECT_LT(worst, kOnSurface * p.size) << "platform " << platform;
    }
}

TEST_P(SynthScan, LinesFollowTheScanMode)
{
    SynthParams p = params();
    p.noise = 0.1; // noise runs along the ray, so it must not break any of this
    const SynthResult result = synthesize(p);
    const ScanCloud& cloud = result.cloud;
    ASSERT_GT(cloud.line_count(), 1u);
    if (p.mode == ScanMode::Translating)
    {
        float previous_z = -std::numeric_limits<float>::infinity();
        for (std::size_t k = 0; k < cloud.line_count(); ++k)
        {
            const auto [begin, end] = cloud.line_range(k);
            const float z = cloud.positions[begin].z();
            EXPECT_GT(z, previous_z) << "line " << k;
            previous_z = z;
            for (std::size_t i = begin + 1; i < end; ++i)
            {
                EXPECT_EQ(cloud.positions[i].z(), z) << "line " << k << ", point " << i;
                EXPECT_GT(cloud.positions[i].x(), cloud.positions[i - 1].x()) << "point " << i;
            }
        }
        return;
    }
    // Rotating: every profile is recorded (the ray always hits something), line k lies in the
    // half-plane at 2 pi k / lines, and its samples climb in z.
    ASSERT_EQ(cloud.line_count(), p.lines);
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const double theta = 2.0 * std::numbers::pi * static_cast<double>(k) / p.lines;
        const Vec3d u(std::cos(theta), std::sin(theta), 0.0);
        const auto [begin, end] = cloud.line_range(k);
        for (std::size_t i = begin; i < end; ++i)
        {
            const Vec3d q = cloud.world(i);
            const Vec3d flat(q.x(), q.y(), 0.0);
            EXPECT_GT(flat.dot(u), 0.0) << "line " << k << ", point " << i;
            EXPECT_LT(std::abs(u.cross(flat).z()), 1e-5 * flat.norm())
                << "line " << k << ", point " << i;
            if (i > begin)
            {
                EXPECT_GT(cloud.positions[i].z(), cloud.positions[i - 1].z()) << "point " << i;
            }
        }
    }
}

TEST_P(SynthScan, SpacingIsTheStepBetweenSampleSlots)
{
    const SynthParams p = params();
    const SynthResult result = synthesize(p);
    const ScanCloud& cloud = result.cloud;
    const double spacing = result.truth.spacing;
    std::size_t checked = 0;
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        for (std::size_t i = begin + 1; i < end; ++i)
        {
            // translating: the samples sweep x; rotating: they sweep z
            const double step = p.mode == ScanMode::Translating
                                    ? cloud.positions[i].x() - cloud.positions[i - 1].x()
                                    : cloud.positions[i].z() - cloud.positions[i - 1].z();
            const double slots = cloud.sample_index[i] - cloud.sample_index[i - 1];
            EXPECT_NEAR(step, slots * spacing, 1e-5 * p.size) << "point " << i;
            ++checked;
        }
    }
    EXPECT_GT(checked, cloud.size() / 2);
}

TEST_P(SynthScan, SpikesStandOffTheSurfaceAndCleanPointsStayOnIt)
{
    SynthParams p = params();
    p.spike_rate = 0.02;
    const SynthResult result = synthesize(p);
    const double height = 0.1 * p.size; // spike_height = 0 means 0.1 size
    std::size_t spikes = 0;
    for (std::size_t i = 0; i < result.cloud.size(); ++i)
    {
        const double d = surface_distance(p, result.cloud.world(i));
        if (result.truth.spike[i])
        {
            ++spikes;
            EXPECT_GT(d, 0.5 * height) << "spike " << i;
        }
        else
        {
            EXPECT_LT(d, kOnSurface * p.size) << "clean point " << i;
        }
    }
    EXPECT_GT(spikes, 0u);
}

TEST_P(SynthScan, SpikesHaveCleanNeighboursOnTheirLine)
{
    SynthParams p = params();
    p.spike_rate = 0.05;
    p.platform = true;
    const SynthResult result = synthesize(p);
    const ScanCloud& cloud = result.cloud;
    const Mask& spike = result.truth.spike;
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        EXPECT_FALSE(spike[begin]) << "first point of line " << k;
        EXPECT_FALSE(spike[end - 1]) << "last point of line " << k;
        for (std::size_t i = begin; i < end;)
        {
            if (!spike[i])
            {
                ++i;
                continue;
            }
            std::size_t run_end = i;
            while (run_end < end && spike[run_end])
                ++run_end;
            EXPECT_LE(run_end - i, 2u) << "spike run at " << i;
            ASSERT_GE(i, begin + 3) << "spike " << i << " too near the line start";
            ASSERT_LE(run_end + 3, end) << "spike " << i << " too near the line end";
            for (std::size_t j = i - 3; j < run_end + 3; ++j)
            {
                if (j >= i && j < run_end)
                    continue;
                EXPECT_FALSE(spike[j]) << "spike " << i << " has a spike neighbour at " << j;
                EXPECT_FALSE(result.truth.platform[j]) << "spike " << i << " on the platform";
            }
            i = run_end;
        }
    }
}

TEST_P(SynthScan, NoiseMovesPointsAlongTheRayOnly)
{
    SynthParams p = params();
    const SynthResult clean = synthesize(p);
    p.noise = 0.2;
    const SynthResult noisy = synthesize(p);
    ASSERT_EQ(noisy.cloud.size(), clean.cloud.size());
    ASSERT_EQ(noisy.cloud.line_offsets, clean.cloud.line_offsets);
    double sum2 = 0.0;
    for (std::size_t i = 0; i < clean.cloud.size(); ++i)
    {
        const Vec3d a = clean.cloud.world(i);
        const Vec3d b = noisy.cloud.world(i);
        EXPECT_EQ(a.z(), b.z()) << "point " << i;
        if (p.mode == ScanMode::Translating)
        {
            EXPECT_EQ(a.x(), b.x()) << "point " << i;
        }
        else
        {
            EXPECT_LT(std::abs(a.x() * b.y() - a.y() * b.x()), 1e-5 * a.squaredNorm())
                << "point " << i << " left its profile";
        }
        sum2 += (b - a).squaredNorm();
    }
    const double sigma = std::sqrt(sum2 / static_cast<double>(clean.cloud.size()));
    EXPECT_NEAR(sigma, p.noise, 0.1 * p.noise);
}

TEST_P(SynthScan, SameSeedSameScanOtherSeedOtherScan)
{
    SynthParams p = params();
    p.noise = 0.1;
    p.spike_rate = 0.01;
    p.broken_lines = 2;
    const SynthResult a = synthesize(p);
    const SynthResult b = synthesize(p);
    EXPECT_EQ(a.cloud.positions, b.cloud.positions);
    EXPECT_EQ(a.cloud.colors, b.cloud.colors);
    EXPECT_EQ(a.cloud.sample_index, b.cloud.sample_index);
    EXPECT_EQ(a.cloud.line_offsets, b.cloud.line_offsets);
    EXPECT_EQ(a.truth.spike, b.truth.spike);
    EXPECT_EQ(a.truth.broken_lines, b.truth.broken_lines);
    p.seed += 1;
    const SynthResult c = synthesize(p);
    EXPECT_NE(a.cloud.positions, c.cloud.positions);
    EXPECT_NE(a.truth.spike, c.truth.spike);
}

std::string scan_case_name(const ::testing::TestParamInfo<SynthScan::ParamType>& param_info)
{
    return case_name(std::get<0>(param_info.param), std::get<1>(param_info.param));
}

INSTANTIATE_TEST_SUITE_P(SynthEveryObject, SynthScan,
                         ::testing::Combine(::testing::ValuesIn(kObjects),
                                            ::testing::ValuesIn(test::kScanModes)),
                         scan_case_name);

TEST(SynthRotating, LastProfileNeighboursTheFirst)
{
    for (const SynthObject object : kObjects)
    {
        const SynthParams p = small_scan(object, ScanMode::Rotating);
        const ScanCloud cloud = synthesize(p).cloud;
        ASSERT_EQ(cloud.line_count(), p.lines) << to_string(object);
        const double step = 2.0 * std::numbers::pi / p.lines;
        for (std::size_t k = 0; k < cloud.line_count(); ++k)
        {
            const std::size_t next = (k + 1) % cloud.line_count();
            const double a = angle_of(cloud.positions[cloud.line_range(k).first]);
            const double b = angle_of(cloud.positions[cloud.line_range(next).first]);
            EXPECT_NEAR(turn(a, b), step, 1e-5) << to_string(object) << ", line " << k;
        }
    }
}

TEST(SynthSpikes, CountFollowsTheRateHalfSingleHalfDouble)
{
    for (const auto& [object, mode] : {std::pair{SynthObject::Vase, ScanMode::Rotating},
                                       std::pair{SynthObject::Sphere, ScanMode::Translating},
                                       std::pair{SynthObject::FlowerPot, ScanMode::Rotating}})
    {
        for (const double rate : {0.01, 0.05})
        {
            SynthParams p;
            p.object = object;
            p.mode = mode;
            p.spike_rate = rate;
            p.platform = true;
            const SynthResult result = synthesize(p);
            const ScanCloud& cloud = result.cloud;
            std::size_t object_points = 0;
            std::size_t spikes = 0;
            std::size_t singles = 0;
            std::size_t doubles = 0;
            for (std::size_t i = 0; i < cloud.size(); ++i)
            {
                object_points += !result.truth.platform[i];
                spikes += result.truth.spike[i];
                const bool starts = result.truth.spike[i] && (i == 0 || !result.truth.spike[i - 1]);
                if (starts)
                    (i + 1 < cloud.size() && result.truth.spike[i + 1] ? doubles : singles) += 1;
            }
            const double expected = rate * static_cast<double>(object_points);
            const std::string what = case_name(object, mode) + " rate " + std::to_string(rate);
            EXPECT_NEAR(static_cast<double>(spikes), expected, 0.02 * expected + 2) << what;
            EXPECT_LE(std::abs(static_cast<long>(singles) - static_cast<long>(doubles)), 1) << what;
        }
    }
}

TEST(SynthSpikes, MoveOnlyTheirPointsAlongTheRayBySpikeHeight)
{
    for (const ScanMode mode : test::kScanModes)
    {
        SynthParams p = small_scan(SynthObject::Vase, mode);
        p.noise = 0.05;
        p.spike_height = 4.0;
        const SynthResult clean = synthesize(p);
        p.spike_rate = 0.03;
        const SynthResult spiked = synthesize(p);
        ASSERT_EQ(spiked.cloud.line_offsets, clean.cloud.line_offsets);
        std::size_t spikes = 0;
        for (std::size_t i = 0; i < clean.cloud.size(); ++i)
        {
            const Vec3d a = clean.cloud.world(i);
            const Vec3d b = spiked.cloud.world(i);
            if (!spiked.truth.spike[i])
            {
                EXPECT_EQ(a, b) << "clean point " << i << " moved";
                continue;
            }
            ++spikes;
            const Vec3d offset = b - a;
            EXPECT_GE(offset.norm(), 0.7 * p.spike_height - 1e-4) << "spike " << i;
            EXPECT_LE(offset.norm(), 1.3 * p.spike_height + 1e-4) << "spike " << i;
            EXPECT_NEAR(offset.z(), 0.0, 1e-6) << "spike " << i;
            // along the ray: y when translating, radial when rotating
            const Vec3d ray = mode == ScanMode::Translating ? Vec3d::UnitY()
                                                            : Vec3d(a.x(), a.y(), 0.0).normalized();
            EXPECT_LT(offset.cross(ray).norm(), 1e-4 * offset.norm()) << "spike " << i;
            // a two-point spike moves both points the same way
            if (i > 0 && spiked.truth.spike[i - 1])
            {
                const Vec3d previous = spiked.cloud.world(i - 1) - clean.cloud.world(i - 1);
                EXPECT_NEAR(offset.norm(), previous.norm(), 1e-4) << "spike " << i;
                EXPECT_GT(offset.dot(previous), 0.0) << "spike " << i;
            }
        }
        EXPECT_GT(spikes, 0u);
    }
}

TEST(SynthBox, HoleLeavesGapsOnlyAtItsHeight)
{
    for (const ScanMode mode : test::kScanModes)
    {
        const SynthParams p = small_scan(SynthObject::Box, mode);
        const SynthResult result = synthesize(p);
        const ScanCloud& cloud = result.cloud;
        const double hole_low = (0.5 - 0.15) * p.size;
        const double hole_high = (0.5 + 0.15) * p.size;
        std::size_t gaps = 0;
        for (std::size_t k = 0; k < cloud.line_count(); ++k)
        {
            const auto [begin, end] = cloud.line_range(k);
            for (std::size_t i = begin + 1; i < end; ++i)
            {
                if (cloud.sample_index[i] == cloud.sample_index[i - 1] + 1)
                    continue;
                ++gaps;
                // the missed samples lie between the two points around the gap
                const double z = mode == ScanMode::Translating
                                     ? cloud.positions[i].z()
                                     : 0.5 * (cloud.positions[i].z() + cloud.positions[i - 1].z());
                EXPECT_GT(z, hole_low) << "gap in line " << k;
                EXPECT_LT(z, hole_high) << "gap in line " << k;
            }
        }
        EXPECT_GT(gaps, 0u) << to_string(mode);
    }
}

TEST(SynthColors, VaseAndSphereHaveBoundariesAlongBothLineDirections)
{
    for (const SynthObject object : {SynthObject::Vase, SynthObject::Sphere})
    {
        for (const ScanMode mode : test::kScanModes)
        {
            const ScanCloud cloud = synthesize(small_scan(object, mode)).cloud;
            std::size_t crossing = 0;
            for (std::size_t k = 0; k < cloud.line_count(); ++k)
                crossing += boundaries_on_line(cloud, k) > 0;
            // Rotating profiles all cross the horizontal band or caps; translating lines cross
            // the vase's stripes, and the sphere's meridian or cap edges in its white band.
            const double share = mode == ScanMode::Rotating ? 1.0 : 0.3;
            EXPECT_GE(static_cast<double>(crossing),
                      share * static_cast<double>(cloud.line_count()))
                << case_name(object, mode);
        }
    }
}

TEST(SynthPlatform, PointsAreFlaggedAndLieUnderTheObject)
{
    for (const SynthObject object : kObjects)
    {
        for (const ScanMode mode : test::kScanModes)
        {
            SynthParams p = small_scan(object, mode);
            const std::string what = case_name(object, mode);
            const SynthResult without = synthesize(p);
            for (std::size_t i = 0; i < without.cloud.size(); ++i)
            {
                ASSERT_GE(without.cloud.positions[i].z(), 0.0f) << what << ", point " << i;
                ASSERT_FALSE(without.truth.platform[i]) << what << ", point " << i;
            }
            p.platform = true;
            const SynthResult with = synthesize(p);
            std::size_t flagged = 0;
            for (std::size_t i = 0; i < with.cloud.size(); ++i)
            {
                const float z = with.cloud.positions[i].z();
                if (with.truth.platform[i])
                {
                    ++flagged;
                    EXPECT_LT(z, 0.0f) << what << ", point " << i;
                    EXPECT_GE(z, -0.05 * p.size) << what << ", point " << i;
                }
                else
                {
                    EXPECT_GE(z, 0.0f) << what << ", point " << i;
                }
            }
            EXPECT_GT(flagged, 0u) << what;
        }
    }
}

TEST(SynthBrokenLines, AreShortStrayLinesAtTheEnd)
{
    for (const ScanMode mode : test::kScanModes)
    {
        SynthParams p = small_scan(SynthObject::Sphere, mode);
        const std::size_t scanned_lines = synthesize(p).cloud.line_count();
        p.broken_lines = 40;
        const SynthResult result = synthesize(p);
        const ScanCloud& cloud = result.cloud;
        ASSERT_EQ(cloud.line_count(), scanned_lines + p.broken_lines);
        ASSERT_EQ(result.truth.broken_lines.size(), p.broken_lines);
        for (std::size_t b = 0; b < p.broken_lines; ++b)
        {
            const std::size_t k = result.truth.broken_lines[b];
            EXPECT_EQ(k, scanned_lines + b);
            EXPECT_GE(cloud.line_size(k), 2u) << "line " << k;
            EXPECT_LE(cloud.line_size(k), 5u) << "line " << k;
            const auto [begin, end] = cloud.line_range(k);
            for (std::size_t i = begin; i < end; ++i)
            {
                EXPECT_FALSE(result.truth.spike[i]);
                EXPECT_FALSE(result.truth.platform[i]);
                EXPECT_LT(surface_distance(p, cloud.world(i)), 0.2 * p.size) << "point " << i;
                if (mode == ScanMode::Translating)
                {
                    EXPECT_EQ(cloud.positions[i].z(), cloud.positions[begin].z());
                }
            }
        }
    }
}

TEST(SynthParams, OutOfRangeFieldsThrowNamingTheField)
{
    const std::vector<std::pair<std::string, std::function<void(SynthParams&)>>> cases{
        {"SynthParams.lines", [](SynthParams& p) { p.lines = 1; }},
        {"SynthParams.points_per_line", [](SynthParams& p) { p.points_per_line = 0; }},
        {"SynthParams.size", [](SynthParams& p) { p.size = 0.0; }},
        {"SynthParams.size", [](SynthParams& p) { p.size = std::nan(""); }},
        {"SynthParams.noise", [](SynthParams& p) { p.noise = -0.1; }},
        {"SynthParams.noise",
         [](SynthParams& p) { p.noise = std::numeric_limits<double>::infinity(); }},
        {"SynthParams.spike_rate", [](SynthParams& p) { p.spike_rate = 0.3; }},
        {"SynthParams.spike_rate", [](SynthParams& p) { p.spike_rate = -0.01; }},
        {"SynthParams.spike_height", [](SynthParams& p) { p.spike_height = -1.0; }},
        {"SynthParams.mode", [](SynthParams& p) { p.mode = ScanMode::Unknown; }},
        {"SynthParams.object", [](SynthParams& p) { p.object = static_cast<SynthObject>(42); }},
        {"SynthParams.lines * SynthParams.points_per_line",
         [](SynthParams& p) { p.lines = p.points_per_line = 100000; }},
    };
    for (const auto& [field, mutate] : cases)
    {
        SynthParams p;
        mutate(p);
        EXPECT_THAT([&] { (void)synthesize(p); }, ThrowsMessage<InvalidInput>(HasSubstr(field)));
        EXPECT_THAT([&] { (void)surface_distance(p, Vec3d::Zero()); },
                    ThrowsMessage<InvalidInput>(HasSubstr(field)));
    }
    SynthParams p;
    p.lines = 1;
    EXPECT_THAT([&] { (void)synthesize(p); }, ThrowsMessage<InvalidInput>(HasSubstr("not 1")));
}

TEST(SynthObjectNames, RoundTripAndUnknownNamesListTheValidOnes)
{
    for (const SynthObject object : kObjects)
        EXPECT_EQ(synth_object_from_string(to_string(object)), object);
    EXPECT_EQ(synth_object_from_string("flowerpot"), SynthObject::FlowerPot);
    EXPECT_THAT([] { (void)synth_object_from_string("teapot"); },
                ThrowsMessage<InvalidInput>(AllOf(HasSubstr("teapot"), HasSubstr("sphere"),
                                                  HasSubstr("vase"), HasSubstr("box"),
                                                  HasSubstr("flowerpot"))));
    EXPECT_THROW((void)synth_object_from_string(""), InvalidInput);
}

TEST(SynthSurfaceDistance, MatchesTheDocumentedShapes)
{
    SynthParams p;
    const double s = p.size;
    const double eps = 1e-6 * s;
    p.object = SynthObject::Sphere; // radius size/2 about (0, 0, size/2)
    EXPECT_NEAR(surface_distance(p, {0.0, 0.0, 0.5 * s}), 0.5 * s, eps);
    EXPECT_NEAR(surface_distance(p, {0.0, 0.8 * s, 0.5 * s}), 0.3 * s, eps);
    p.object = SynthObject::Vase; // widest, 0.4 size, at 0.35 size
    EXPECT_NEAR(surface_distance(p, {0.5 * s, 0.0, 0.35 * s}), 0.1 * s, 1e-4 * s);
    EXPECT_NEAR(surface_distance(p, {0.0, 0.0, 1.1 * s}), 0.1 * s, eps);   // closed at the top
    EXPECT_NEAR(surface_distance(p, {0.0, 0.0, 0.02 * s}), 0.02 * s, eps); // and at the bottom
    p.object = SynthObject::FlowerPot; // lip radius 0.45 size from 0.85 size to the top
    EXPECT_NEAR(surface_distance(p, {0.0, -0.6 * s, 0.95 * s}), 0.15 * s, eps);
    p.object = SynthObject::Box; // hole of radius 0.15 size through the middle
    EXPECT_NEAR(surface_distance(p, {0.0, 0.0, 0.5 * s}), 0.15 * s, eps);
    EXPECT_NEAR(surface_distance(p, {0.0, 0.0, 0.1 * s}), 0.1 * s, eps); // above the bottom
    p.platform = true; // disc of thickness 0.05 size under z = 0
    EXPECT_NEAR(surface_distance(p, {0.0, 0.0, -0.25 * s}), 0.2 * s, eps);
}

TEST(SynthSurfaceDistance, IsADistance)
{
    // |d(a) - d(b)| <= |a - b| holds for the distance to any set; a wrong formula breaks it.
    std::mt19937_64 engine(7);
    std::uniform_real_distribution<double> coordinate(-80.0, 180.0);
    for (const SynthObject object : kObjects)
    {
        SynthParams p;
        p.object = object;
        p.platform = true;
        for (int trial = 0; trial < 2000; ++trial)
        {
            const Vec3d a(coordinate(engine), coordinate(engine), coordinate(engine));
            const Vec3d b =
                a + Vec3d(coordinate(engine), coordinate(engine), coordinate(engine)) * 0.02;
            const double da = surface_distance(p, a);
            const double db = surface_distance(p, b);
            ASSERT_GE(da, 0.0);
            EXPECT_LE(std::abs(da - db), (a - b).norm() + 1e-6 * p.size)
                << to_string(object) << " at " << a.transpose() << " and " << b.transpose();
        }
    }
}

TEST(SynthScale, MillionPointScan)
{
    SynthParams p;
    p.object = SynthObject::Vase;
    p.mode = ScanMode::Rotating;
    p.lines = 1000;
    p.points_per_line = 1000;
    const SynthResult result = synthesize(p);
    EXPECT_EQ(result.cloud.size(), 1000000u); // every rotating ray hits the vase
    EXPECT_EQ(result.cloud.line_count(), 1000u);
}

} // namespace
} // namespace colorsurf::synth
