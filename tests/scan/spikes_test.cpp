// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/scan/spikes.h"
#include "colorsurf/synth/synth.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

namespace colorsurf::scan
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

struct Case
{
    synth::SynthObject object;
    ScanMode mode;
};

class RemoveSpikes : public testing::TestWithParam<Case>
{
};

// SPEC §3 must-have: >= 99 % of injected single- and two-point spikes go, <= 0.5 % of clean
// points go, in both scan modes, on every object (steps, holes and rims included).
TEST_P(RemoveSpikes, FindsInjectedSpikesAndSparesCleanPoints)
{
    const synth::SynthParams params{.object = GetParam().object,
                                    .mode = GetParam().mode,
                                    .lines = 120,
                                    .points_per_line = 400,
                                    .noise = 0.02,
                                    .spike_rate = 0.01,
                                    .seed = 11};
    const synth::SynthResult scan = synth::synthesize(params);
    const SpikeResult result = remove_spikes(scan.cloud);
    std::size_t spikes = 0, found = 0, clean = 0, lost = 0;
    for (std::size_t i = 0; i < scan.cloud.size(); ++i)
    {
        if (scan.truth.spike[i])
        {
            ++spikes;
            found += result.keep[i] == 0;
        }
        else
        {
            ++clean;
            lost += result.keep[i] == 0;
        }
    }
    ASSERT_GT(spikes, 100u);
    EXPECT_GE(double(found), 0.99 * double(spikes)) << found << " of " << spikes;
    EXPECT_LE(double(lost), 0.005 * double(clean)) << lost << " of " << clean;
    EXPECT_EQ(result.removed, found + lost);
    EXPECT_GT(result.run_spikes, 0u);         // the two-point spikes were judged as runs
    EXPECT_EQ(result.params.max_height, 0.0); // derived per point, not one number
}

INSTANTIATE_TEST_SUITE_P(ObjectsAndModes, RemoveSpikes,
                         testing::Values(Case{synth::SynthObject::Sphere, ScanMode::Rotating},
                                         Case{synth::SynthObject::Sphere, ScanMode::Translating},
                                         Case{synth::SynthObject::Vase, ScanMode::Rotating},
                                         Case{synth::SynthObject::Vase, ScanMode::Translating},
                                         Case{synth::SynthObject::Box, ScanMode::Rotating},
                                         Case{synth::SynthObject::Box, ScanMode::Translating},
                                         Case{synth::SynthObject::FlowerPot, ScanMode::Rotating},
                                         Case{synth::SynthObject::FlowerPot,
                                              ScanMode::Translating}));

TEST(RemoveSpikesLine, ThreePointTestOnAHandMadeLine)
{
    // A straight line with one single spike and one two-point spike; ends never go.
    ScanCloud c;
    for (int i = 0; i < 30; ++i)
        c.positions.emplace_back(float(i), 0.0f, 0.0f);
    c.positions[0].y() = 50; // an end point: kept by rule
    c.positions[10].y() = 8;
    c.positions[20].y() = -8;
    c.positions[21].y() = -8;
    c.end_line();
    const auto r = remove_spikes(c, {.max_height = 1.0});
    Keep expected(c.size(), 1);
    expected[10] = expected[20] = expected[21] = 0;
    EXPECT_EQ(r.keep, expected);
    EXPECT_EQ(r.single_spikes, 1u);
    EXPECT_EQ(r.run_spikes, 1u);
}

TEST(RemoveSpikesLine, AStepThatDoesNotComeBackIsKept)
{
    ScanCloud c;
    for (int i = 0; i < 40; ++i)
        c.positions.emplace_back(float(i), i < 20 ? 0.0f : 6.0f, 0.0f);
    c.end_line();
    const auto r = remove_spikes(c, {.max_height = 1.0});
    EXPECT_EQ(r.removed, 0u);
}

TEST(RemoveSpikesLine, MaxRunOneMissesTwoPointSpikes)
{
    ScanCloud c;
    for (int i = 0; i < 30; ++i)
        c.positions.emplace_back(float(i), (i == 14 || i == 15) ? 8.0f : 0.0f, 0.0f);
    c.end_line();
    // Any turn passes the angle test: the height decides.
    const auto r1 = remove_spikes(c, {.max_angle_deg = 1.0, .max_height = 1.0, .max_run = 1});
    const auto r2 = remove_spikes(c, {.max_angle_deg = 1.0, .max_height = 1.0, .max_run = 2});
    EXPECT_LT(r1.removed, 2u);
    EXPECT_EQ(r2.removed, 2u);
}

TEST(RemoveSpikesLine, ResultsDoNotDependOnTheThreadCount)
{
    const auto scan = synth::synthesize(
        {.lines = 200, .points_per_line = 300, .noise = 0.05, .spike_rate = 0.02, .seed = 5});
    Keep one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = remove_spikes(scan.cloud).keep;
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = remove_spikes(scan.cloud).keep;
    }
    EXPECT_EQ(one, two);
}

TEST(RemoveSpikesParams, OutOfRangeValuesNameTheField)
{
    const ScanCloud c;
    EXPECT_THAT([&] { (void)remove_spikes(c, {.max_angle_deg = 0}); },
                ThrowsMessage<InvalidInput>(HasSubstr("SpikeParams.max_angle_deg")));
    EXPECT_THAT([&] { (void)remove_spikes(c, {.max_height = -1}); },
                ThrowsMessage<InvalidInput>(HasSubstr("SpikeParams.max_height")));
    EXPECT_THAT([&] { (void)remove_spikes(c, {.max_run = 0}); },
                ThrowsMessage<InvalidInput>(HasSubstr("SpikeParams.max_run")));
}

} // namespace
} // namespace colorsurf::scan
