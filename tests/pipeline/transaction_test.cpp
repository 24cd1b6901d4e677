// SPDX-License-Identifier: MIT
// Steps are transactions (issue 28): run_step commits the new state or leaves the old one bit
// for bit, whether the step fails, is cancelled, or its progress callback throws. Every
// registered step is cancelled at its first, a middle and its last progress report, and made
// to throw from the callback there; the state's hash must be the input's.
#include "colorsurf/core/channels.h"
#include "colorsurf/core/error.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/pipeline/pipeline.h"
#include "colorsurf/scan/smooth.h"
#include "colorsurf/synth/synth.h"

#include <cstdint>
#include <cstring>
#include <gtest/gtest.h>
#include <span>
#include <stdexcept>
#include <string>

namespace colorsurf
{
namespace
{

// FNV-1a over the bytes of everything a job state holds.
class Hash
{
public:
    template <class T>
    void add(std::span<const T> values)
    {
        add_bytes(values.size());
        raw(values.data(), values.size_bytes());
    }
    template <class T>
    void add(const std::vector<T>& values)
    {
        add(std::span<const T>(values));
    }
    void add_bytes(std::uint64_t v) { raw(&v, sizeof v); }
    std::uint64_t value() const { return h_; }

private:
    void raw(const void* data, std::size_t size)
    {
        const auto* bytes = static_cast<const unsigned char*>(data);
        for (std::size_t i = 0; i < size; ++i)
            h_ = (h_ ^ bytes[i]) * 1099511628211ull;
    }

    std::uint64_t h_ = 14695981039346656037ull;
};

// Every per-vertex channel of a cloud or a mesh: the containers' own list of them.
template <class C>
void add_channels(Hash& h, const C& c)
{
    visit_channels([&](const ChannelInfo&, const auto& values) { h.add(values); }, c);
}

void add_mesh(Hash& h, const TriMesh& m)
{
    add_channels(h, m);
    h.add(m.faces);
}

std::uint64_t hash_of(const pipeline::JobState& s)
{
    Hash h;
    const ScanCloud& c = s.cloud;
    add_channels(h, c);
    h.add(c.line_offsets);
    h.add_bytes(static_cast<std::uint64_t>(c.mode));
    h.add(std::span<const double>(c.origin.data(), 3));
    h.add_bytes(s.faces.has_value());
    if (s.faces)
        h.add(*s.faces);
    h.add_bytes(s.fitted.has_value());
    if (s.fitted)
    {
        for (const BSplineCurve& curve : s.fitted->curves)
        {
            h.add(curve.knots);
            h.add(curve.control);
        }
        h.add_bytes(s.fitted->surfaces.size());
        add_mesh(h, s.fitted->sampled);
    }
    return h.value();
}

// A small colored scan with noise and spikes, its line breaks found (as every front does).
pipeline::JobState scan_state()
{
    synth::SynthParams p;
    p.lines = 24;
    p.points_per_line = 80;
    p.noise = 0.05;
    p.spike_rate = 0.01;
    pipeline::JobState state{synth::synthesize(p).cloud, {}, {}};
    ensure_line_breaks(state.cloud);
    return state;
}

// The state a step starts from: a meshed scan for the mesh steps.
pipeline::JobState start_for(const pipeline::Step& step)
{
    pipeline::JobState state = scan_state();
    if (step.needs_mesh)
    {
        const pipeline::Step& mesh = *pipeline::find_step("mesh");
        (void)pipeline::run_step(mesh, state, mesh.defaults());
    }
    return state;
}

// The progress reports a run of `step` makes.
std::size_t reports_of(const pipeline::Step& step, pipeline::JobState state)
{
    std::size_t n = 0;
    // Every report delivered (no interval), so a second run reaches the same ones.
    const Progress counting([&](std::string_view, std::size_t, std::size_t) { ++n; },
                            Progress::Clock::duration::zero());
    pipeline::StepContext ctx;
    ctx.progress = &counting;
    (void)pipeline::run_step(step, state, step.defaults(), ctx);
    return n;
}

TEST(StepTransactions, CancelOrAThrowingCallbackLeavesTheStateBitForBit)
{
    std::size_t steps_with_reports = 0;
    for (const pipeline::Step& step : pipeline::steps())
    {
        const pipeline::JobState start = start_for(step);
        const std::uint64_t before = hash_of(start);
        const std::size_t n = reports_of(step, start);
        if (n == 0)
            continue; // nothing to cancel at; its errors are the other test's
        ++steps_with_reports;
        for (const std::size_t at : {std::size_t(1), (n + 1) / 2, n})
        {
            for (const bool cancel : {true, false})
            {
                pipeline::JobState state = start;
                std::size_t seen = 0;
                Progress* self = nullptr;
                Progress progress(
                    [&](std::string_view, std::size_t, std::size_t)
                    {
                        if (++seen != at)
                            return;
                        if (!cancel)
                            throw std::runtime_error("the host's callback failed");
                        self->cancel();
                    },
                    Progress::Clock::duration::zero());
                self = &progress;
                pipeline::StepContext ctx;
                ctx.progress = &progress;
                const std::string what = std::string(step.key) + " at report " +
                                         std::to_string(at) + " of " + std::to_string(n) +
                                         (cancel ? ", cancelled" : ", the callback threw");
                if (cancel)
                    EXPECT_THROW((void)pipeline::run_step(step, state, step.defaults(), ctx),
                                 Cancelled)
                        << what;
                else
                    EXPECT_THROW((void)pipeline::run_step(step, state, step.defaults(), ctx),
                                 std::runtime_error)
                        << what;
                EXPECT_EQ(hash_of(state), before) << what;
            }
        }
    }
    EXPECT_GE(steps_with_reports, 6u) << "most steps report progress";
}

// A step that fails half-way (here: its parameters rejected by the algorithm after reading the
// data) leaves the state too, and a successful run does change it.
TEST(StepTransactions, AFailingStepLeavesTheStateAndASuccessfulOneCommits)
{
    const pipeline::Step& smooth = *pipeline::find_step("smooth");
    pipeline::JobState state = scan_state();
    const std::uint64_t before = hash_of(state);
    pipeline::StepParams bad = smooth.defaults();
    bad.as<scan::SmoothParams>().lambda = 0.9; // mu -0.53 is not below -lambda
    EXPECT_THROW((void)pipeline::run_step(smooth, state, bad), InvalidParameter);
    EXPECT_EQ(hash_of(state), before);
    (void)pipeline::run_step(smooth, state, smooth.defaults());
    EXPECT_NE(hash_of(state), before);
}

} // namespace
} // namespace colorsurf
