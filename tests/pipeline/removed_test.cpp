// SPDX-License-Identifier: MIT
// Every step that deletes points says which it kept (Step::deletes, StepOutcome::kept, issue 31):
// kept and removed points add up to the input exactly, every channel and the lines with them.
#include "colorsurf/core/channels.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/pipeline/delete.h"
#include "colorsurf/pipeline/pipeline.h"
#include "colorsurf/synth/depth_frame.h"

#include <algorithm>
#include <gtest/gtest.h>
#include <string>

namespace colorsurf::removed_test
{
namespace
{

// A small depth frame (a floor, a table, walls) with spikes, and five stray lines of three
// points each floating in front of it: something for every deleting step to delete.
ScanCloud dirty_frame()
{
    ScanCloud c =
        synth::synthesize_depth_frame({.width = 160, .height = 120, .spike_rate = 0.01}).cloud;
    for (int k = 0; k < 5; ++k)
    {
        for (int j = 0; j < 3; ++j)
        {
            c.positions.emplace_back(-0.3f + 0.15f * float(k) + 0.004f * float(j), -0.2f, 0.6f);
            if (c.has_colors())
                c.colors.push_back({255, 0, 255});
            if (c.has_sample_index())
                c.sample_index.push_back(std::uint32_t(j));
        }
        c.end_line();
    }
    validate(c);
    ensure_line_breaks(c);
    return c;
}

// The parameters that make `step` delete something of dirty_frame(): its defaults, with a box
// (the lower half of the frame, y down) for a step that deletes a region.
pipeline::StepParams deleting_params(const pipeline::Step& step, const ScanCloud& cloud)
{
    pipeline::StepParams params = step.defaults();
    const BBox b = bounding_box(cloud);
    for (ParamField& f : params.fields())
        if (f.info.key == "box")
        {
            const std::vector<double> box{
                b.min.x(), b.min.y(), b.min.z(), b.max.x(), 0.5 * (b.min.y() + b.max.y()),
                b.max.z()};
            set_vector(f.ref, box, "box");
        }
    return params;
}

// The points of `cloud` flagged in `keep`, channel by channel, with no line logic: what a
// deletion must leave of each channel but the line breaks.
template <class T>
std::vector<T> picked(const std::vector<T>& values, const Keep& keep, bool kept)
{
    std::vector<T> out;
    for (std::size_t i = 0; i < values.size(); ++i)
        if ((keep[i] != 0) == kept)
            out.push_back(values[i]);
    return out;
}

TEST(DeletingSteps, KeptAndRemovedAddUpToTheInput)
{
    const ScanCloud input = dirty_frame();
    std::size_t deleting = 0;
    for (const pipeline::Step& step : pipeline::steps())
    {
        const std::string key(step.key);
        if (!step.deletes && key != "smooth")
            continue;
        pipeline::JobState state;
        state.cloud = input;
        Keep kept(3, 1); // emptied for a step that does not delete
        (void)pipeline::run_step(step, state, deleting_params(step, input), {}, &kept);
        if (!step.deletes)
        {
            EXPECT_TRUE(kept.empty()) << key;
            continue;
        }
        ++deleting;
        ASSERT_EQ(kept.size(), input.size()) << key;
        EXPECT_EQ(kept.count(), state.cloud.size()) << key;
        EXPECT_LT(state.cloud.size(), input.size()) << key << " deleted nothing here";
        const ScanCloud removed = pipeline::removed_points(input, kept);
        EXPECT_EQ(removed.size() + state.cloud.size(), input.size()) << key;
        // Each channel: the kept points in order in OUT, the others in order in the removed.
        visit_channels(
            [&](const ChannelInfo& info, const auto& in, const auto& out, const auto& gone)
            {
                if (info.name == channel::line_break.name)
                    return; // cuts become breaks on both sides
                EXPECT_EQ(out, picked(in, kept, true)) << key << ": " << info.name;
                EXPECT_EQ(gone, picked(in, kept, false)) << key << ": " << info.name;
            },
            input, state.cloud, removed);
        validate(removed);
        EXPECT_EQ(removed.line_break.size(), removed.size()) << key;
    }
    EXPECT_GE(deleting, 5u) << "delete_region, outliers, planes, delete_broken_lines, despike";
}

TEST(DeletingSteps, RemovedPointsBreakWhereKeptOnesWereBetween)
{
    ScanCloud c;
    for (int i = 0; i < 6; ++i)
        c.positions.emplace_back(float(i), 0.0f, 0.0f);
    c.end_line();
    c.line_break.assign(6, 0);
    const Keep kept(Mask{1, 0, 1, 0, 0, 1});
    const ScanCloud removed = pipeline::removed_points(c, kept);
    ASSERT_EQ(removed.size(), 3u);
    EXPECT_EQ(removed.positions[0].x(), 1.0f);
    EXPECT_EQ(removed.positions[1].x(), 3.0f);
    EXPECT_EQ(removed.line_break, (Mask{0, 1, 0})) << "point 2 kept between 1 and 3";
    EXPECT_THROW((void)pipeline::removed_points(c, Keep(5, 1)), InvalidInput);
}

TEST(DeletingSteps, RunStepRefusesADeletingStepThatDoesNotSayWhatItKept)
{
    pipeline::Step step = *pipeline::find_step("despike");
    const auto run = step.run;
    step.run = [run](pipeline::JobState& s, const pipeline::StepParams& p,
                     const pipeline::StepContext& ctx)
    {
        pipeline::StepOutcome o = run(s, p, ctx);
        o.kept.reset();
        return o;
    };
    pipeline::JobState state;
    state.cloud = dirty_frame();
    const std::size_t before = state.cloud.size();
    EXPECT_THROW((void)pipeline::run_step(step, state, step.defaults()), InvalidInput);
    EXPECT_EQ(state.cloud.size(), before) << "the state is left as it was";
}

} // namespace
} // namespace colorsurf::removed_test
