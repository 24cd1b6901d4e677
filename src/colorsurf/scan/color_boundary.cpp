// SPDX-License-Identifier: MIT
// Color boundaries (SPEC §5, thesis 3.4.1). Each scan line is independent, so lines run in
// parallel and every task writes only its own line's flags: the mask is the same for any thread
// count.
#include "colorsurf/scan/color_boundary.h"

#include "colorsurf/core/error.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <vector>

namespace colorsurf::scan
{
namespace
{

void check_params(const ColorBoundaryParams& params)
{
    if (params.metric != ColorMetric::L1 && params.metric != ColorMetric::L2 &&
        params.metric != ColorMetric::DeltaE76)
        throw InvalidInput("ColorBoundaryParams.metric is not a ColorMetric, got " +
                           std::to_string(static_cast<int>(params.metric)));
    if (!(std::isfinite(params.threshold) && params.threshold >= 0.0))
        throw InvalidInput(
            "ColorBoundaryParams.threshold must be finite and >= 0 (0 = the metric's default), "
            "got " +
            readable_number(params.threshold));
}

// "Colors i and j differ by more than tau", specialised per metric so the per-pair test is a
// few integer operations (L1, L2) or a squared float distance (ΔE on precomputed Lab): no sqrt.
// For an integer d, d > t <=> d > floor(t); clamped above the largest d (3 * 255^2).
int integer_threshold(double t)
{
    return static_cast<int>(std::min(std::floor(t), 200000.0));
}

struct L1Exceeds
{
    const Rgb8* colors;
    int tau; // integer_threshold(tau)
    bool operator()(std::size_t i, std::size_t j) const
    {
        const Rgb8 a = colors[i], b = colors[j];
        const int d = std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
        return d > tau;
    }
};

struct L2Exceeds
{
    const Rgb8* colors;
    int tau_squared; // integer_threshold(tau²)
    bool operator()(std::size_t i, std::size_t j) const
    {
        const Rgb8 a = colors[i], b = colors[j];
        const int dr = a.r - b.r, dg = a.g - b.g, db = a.b - b.b;
        return dr * dr + dg * dg + db * db > tau_squared;
    }
};

struct LabExceeds
{
    const std::array<float, 3>* lab;
    double tau_squared;
    bool operator()(std::size_t i, std::size_t j) const
    {
        const auto& a = lab[i];
        const auto& b = lab[j];
        const double dl = a[0] - b[0], da = a[1] - b[1], db = a[2] - b[2];
        return dl * dl + da * da + db * db > tau_squared;
    }
};

// Calls fn(i, j) for each point i of line [b, e) with j its nearest point of line [nb, ne):
// by sample_index when both lines have non-decreasing indices (a two-pointer merge), else by
// proportional position in the line (index i - b of e - b maps to the same fraction of the other).
template <typename Fn>
void for_nearest(const ScanCloud& cloud, bool by_sample, std::size_t b, std::size_t e,
                 std::size_t nb, std::size_t ne, Fn&& fn)
{
    if (by_sample)
    {
        const auto& s = cloud.sample_index;
        std::size_t j = nb;
        for (std::size_t i = b; i < e; ++i)
        {
            while (j + 1 < ne && s[j + 1] <= s[i])
                ++j;
            std::size_t best = j;
            if (j + 1 < ne)
            {
                const auto below = std::llabs(static_cast<long long>(s[i]) - s[j]);
                const auto above = std::llabs(static_cast<long long>(s[j + 1]) - s[i]);
                if (above < below)
                    best = j + 1;
            }
            fn(i, best);
        }
        return;
    }
    const std::size_t n = e - b, m = ne - nb;
    for (std::size_t i = b; i < e; ++i)
    {
        // round((i - b) * (m - 1) / (n - 1)) in integers; a one-point line maps to the middle
        const std::size_t j =
            n == 1 ? (m - 1) / 2 : ((i - b) * (m - 1) * 2 + (n - 1)) / (2 * (n - 1));
        fn(i, nb + j);
    }
}

template <typename Exceeds>
void mark_boundaries(const ScanCloud& cloud, const ColorBoundaryParams& params,
                     const Exceeds& exceeds, Mask& out)
{
    const std::size_t lines = cloud.line_count();
    // A line can be matched by sample_index only if its indices are in order.
    std::vector<std::uint8_t> sorted;
    if (params.across_lines && cloud.has_sample_index())
    {
        sorted.assign(lines, 1);
        for (std::size_t k = 0; k < lines; ++k)
        {
            const auto [b, e] = cloud.line_range(k);
            for (std::size_t i = b + 1; i < e; ++i)
                if (cloud.sample_index[i] < cloud.sample_index[i - 1])
                {
                    sorted[k] = 0;
                    break;
                }
        }
    }
    // The last line neighbours the first in a rotating scan; with two lines that pair is
    // already the (0, 1) pair.
    const bool wrap = cloud.mode == ScanMode::Rotating && lines >= 3;
    std::uint8_t* flags = out.data();

    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lines),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t k = range.begin(); k != range.end(); ++k)
                          {
                              const auto [b, e] = cloud.line_range(k);
                              // Without a branch: a point is marked when the step before
                              // or after it exceeds tau (the flags are 0 on entry).
                              std::uint8_t before = 0;
                              for (std::size_t i = b; i + 1 < e; ++i)
                              {
                                  const std::uint8_t after = exceeds(i, i + 1) ? 1 : 0;
                                  flags[i] = before | after;
                                  before = after;
                              }
                              if (b != e)
                                  flags[e - 1] = before;
                              if (!params.across_lines || b == e)
                                  continue;
                              // Pairs (p, nearest of p in the neighbour) and (nearest of q in this
                              // line, q), so the relation is symmetric; this task marks only the
                              // points of line k.
                              std::array<std::size_t, 2> neighbours{};
                              std::size_t count = 0;
                              if (k > 0)
                                  neighbours[count++] = k - 1;
                              else if (wrap)
                                  neighbours[count++] = lines - 1;
                              if (k + 1 < lines)
                                  neighbours[count++] = k + 1;
                              else if (wrap)
                                  neighbours[count++] = 0;
                              for (std::size_t t = 0; t < count; ++t)
                              {
                                  const std::size_t m = neighbours[t];
                                  const auto [nb, ne] = cloud.line_range(m);
                                  if (nb == ne)
                                      continue;
                                  const bool by_sample = !sorted.empty() && sorted[k] && sorted[m];
                                  for_nearest(cloud, by_sample, b, e, nb, ne,
                                              [&](std::size_t i, std::size_t j)
                                              { flags[i] |= exceeds(i, j) ? 1 : 0; });
                                  for_nearest(cloud, by_sample, nb, ne, b, e,
                                              [&](std::size_t j, std::size_t i)
                                              { flags[i] |= exceeds(j, i) ? 1 : 0; });
                              }
                          }
                      });
}

} // namespace

Mask color_boundaries(const ScanCloud& cloud, const ColorBoundaryParams& params)
{
    check_params(params);
    validate(cloud);
    Mask out(cloud.size(), 0);
    if (!params.enabled || !cloud.has_colors())
        return out;
    const double tau = params.threshold > 0.0 ? params.threshold : default_threshold(params.metric);
    switch (params.metric)
    {
    case ColorMetric::L1:
        mark_boundaries(cloud, params, L1Exceeds{cloud.colors.data(), integer_threshold(tau)}, out);
        break;
    case ColorMetric::L2:
        mark_boundaries(cloud, params, L2Exceeds{cloud.colors.data(), integer_threshold(tau * tau)},
                        out);
        break;
    case ColorMetric::DeltaE76:
    {
        // Once per point, not once per comparison (a point takes part in up to six), and not
        // again for a run of one color, which painted surfaces are full of.
        std::vector<std::array<float, 3>> lab(cloud.size());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.size(), 4096),
                          [&](const tbb::blocked_range<std::size_t>& range)
                          {
                              Rgb8 last = cloud.colors[range.begin()];
                              std::array<float, 3> last_lab = to_lab(last);
                              for (std::size_t i = range.begin(); i != range.end(); ++i)
                              {
                                  if (!(cloud.colors[i] == last))
                                  {
                                      last = cloud.colors[i];
                                      last_lab = to_lab(last);
                                  }
                                  lab[i] = last_lab;
                              }
                          });
        mark_boundaries(cloud, params, LabExceeds{lab.data(), tau * tau}, out);
        break;
    }
    }
    return out;
}

} // namespace colorsurf::scan
