// SPDX-License-Identifier: MIT
#include "colorsurf/scan/spikes.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/core/progress_counter.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_reduce.h>

namespace colorsurf::scan
{

SpikeParams resolve(const SpikeParams& params, const ScanCloud& cloud)
{
    SpikeParams p = params;
    if (!(p.max_angle_deg > 0.0 && p.max_angle_deg <= 180.0))
        throw InvalidInput("SpikeParams.max_angle_deg must be in (0, 180], got " +
                           std::to_string(p.max_angle_deg));
    if (!(p.max_height >= 0.0) || !std::isfinite(p.max_height))
        throw InvalidInput("SpikeParams.max_height must be >= 0, got " +
                           std::to_string(p.max_height));
    if (p.max_run < 1 || p.max_run > 8)
        throw InvalidInput("SpikeParams.max_run must be in 1..8, got " + std::to_string(p.max_run));
    if (!(p.return_factor > 0.0) || !std::isfinite(p.return_factor))
        throw InvalidInput("SpikeParams.return_factor must be > 0, got " +
                           std::to_string(p.return_factor));
    (void)cloud;
    return p;
}

namespace
{

// The derived height limit (SpikeParams::max_height = 0): this many local spacings, and this
// many times the mean chord height of the kNoiseWindow points on each side.
constexpr double kHeightSpacingFactor = 3.0;
constexpr double kNoiseFactor = 6.0;
constexpr std::size_t kNoiseWindow = 8;

struct Counts
{
    std::size_t single = 0, runs = 0, removed = 0;
};

// Judges one line in place; see remove_spikes() for the rule.
Counts judge_line(const std::vector<Vec3f>& pts, std::size_t begin, std::size_t end,
                  const SpikeParams& p, const SamplingScale& scale,
                  const std::optional<SurfaceSteps>& surface, std::vector<float>& noise, Keep& keep)
{
    Counts c;
    if (end - begin < 3)
        return c;
    const bool derived = p.max_height == 0.0;
    if (derived)
    {
        noise.resize(end - begin);
        local_roughness(pts.data() + begin, end - begin, kNoiseWindow, noise.data());
    }
    // Curvature angle above θ_max <=> a·b < cos θ_max |a| |b|, compared squared: no acos, no sqrt.
    const float cos_max = static_cast<float>(std::cos(p.max_angle_deg * std::numbers::pi / 180.0));
    const float cos2_max = cos_max * cos_max;
    // a = P - P0 with a2 = |a|² (known to the caller), b = Q - P.
    const auto sharp = [&](const Vec3f& a, float a2, const Vec3f& b)
    {
        const float d = a.dot(b);
        const float q = a2 * b.squaredNorm();
        if (!(q > 0.0f))
            return false; // a repeated point has no direction
        return cos_max >= 0.0f ? d < 0.0f || d * d < cos2_max * q
                               : d < 0.0f && d * d > cos2_max * q;
    };
    const float return_factor = static_cast<float>(p.return_factor);

    std::size_t p0 = begin;      // last kept point
    std::size_t p0_prev = begin; // the kept point before it, for the local spacing
    std::size_t i = begin + 1;
    while (i + 1 < end)
    {
        const Vec3f P0 = pts[p0];
        const float spacing = static_cast<float>(scale.at(P0));
        // The height limit: given, or above both the sampling scale and the line's own noise
        // here (kNoiseFactor × the mean chord height of the points around: quantized depth
        // steps and range noise are not spikes).
        float h_max = static_cast<float>(p.max_height);
        if (derived)
        {
            h_max = static_cast<float>(std::max(kHeightSpacingFactor * double(spacing),
                                                kNoiseFactor * double(noise[i - begin])));
            // In a scanner's frame, also above what depth noise and quantization make: a pixel
            // one or two disparity levels off its neighbours is no spike.
            if (surface)
                h_max = std::max(h_max, float(kDepthNoiseLevels *
                                              surface->noise.at((P0 - surface->scanner).norm())));
        }
        const float h2_max = h_max * h_max;
        // The line must come back near where it left: spikes return, steps and gaps do not.
        // The local spacing is measured behind P0, on points already judged clean (ahead of the
        // run, a spike's jump back would inflate it); coming back within h_max counts.
        const float local = std::max((P0 - pts[p0_prev]).norm(), spacing);
        std::size_t matched = 0;
        for (std::size_t r = 1; r <= p.max_run && i + r < end; ++r)
        {
            const Vec3f Q = pts[i + r];
            const float limit = return_factor * float(r + 1) * local + h_max;
            const Vec3f chord = Q - P0;
            const float chord2 = chord.squaredNorm();
            if (chord2 > limit * limit)
                continue;
            bool all_off = true;
            for (std::size_t j = i; j < i + r && all_off; ++j)
            {
                const Vec3f a = pts[j] - P0;
                // Chord height: distance from P_j to the line P0 Q (3.4), compared squared. It is
                // at most |a|, so most points need no cross product.
                const float a2 = a.squaredNorm();
                const bool high =
                    a2 > h2_max &&
                    (chord2 > 0 ? a.cross(chord).squaredNorm() > h2_max * chord2 : true);
                all_off = high && sharp(a, a2, Q - pts[j]);
            }
            if (all_off)
            {
                matched = r;
                break;
            }
        }
        if (matched == 0)
        {
            p0_prev = p0;
            p0 = i;
            ++i;
            continue;
        }
        for (std::size_t j = i; j < i + matched; ++j)
            keep[j] = 0;
        (matched == 1 ? c.single : c.runs) += 1;
        c.removed += matched;
        i += matched;
    }
    return c;
}

} // namespace

SpikeResult remove_spikes(const ScanCloud& cloud, const SpikeParams& params,
                          const Progress* progress)
{
    SpikeResult result;
    result.params = resolve(params, cloud);
    result.keep = Keep(cloud.size(), 1);
    const SamplingScale scale = sampling_scale(cloud);
    const std::optional<SurfaceSteps> surface =
        params.max_height == 0.0 ? surface_steps(cloud) : std::nullopt;
    tbb::enumerable_thread_specific<std::vector<float>> buffers;
    detail::ProgressCounter counter(progress, "remove_spikes", cloud.size());
    const auto total = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, cloud.line_count(), 64), Counts{},
        [&](const tbb::blocked_range<std::size_t>& lines, Counts acc)
        {
            std::vector<float>& noise = buffers.local();
            for (std::size_t k = lines.begin(); k != lines.end(); ++k)
            {
                const auto [begin, end] = cloud.line_range(k);
                const Counts c = judge_line(cloud.positions, begin, end, result.params, scale,
                                            surface, noise, result.keep);
                acc.single += c.single;
                acc.runs += c.runs;
                acc.removed += c.removed;
            }
            counter.add(cloud.line_offsets[lines.end()] - cloud.line_offsets[lines.begin()]);
            return acc;
        },
        [](Counts a, const Counts& b)
        {
            a.single += b.single;
            a.runs += b.runs;
            a.removed += b.removed;
            return a;
        });
    result.single_spikes = total.single;
    result.run_spikes = total.runs;
    result.removed = total.removed;
    counter.finish();
    return result;
}

} // namespace colorsurf::scan
