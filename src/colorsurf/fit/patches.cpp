// SPDX-License-Identifier: MIT
#include "colorsurf/fit/patches.h"

#include "colorsurf/core/line_breaks.h"

#include <algorithm>
#include <array>
#include <limits>

namespace colorsurf::fit
{

namespace
{

using Run = std::pair<std::uint32_t, std::uint32_t>;

// How run b (of a line) lies against run a (of the line before): the share of b that overlaps
// a, and the second largest distance from 9 evenly spread points of the overlap to a (by sample
// index when the scan is organized, else to a's nearest point).
struct Contact
{
    double overlap = 0.0;
    double distance = std::numeric_limits<double>::infinity();
};

// Seen from a sensor (surface != nullptr), a pair of samples is measured across the ray in
// spacings there (sampling_scale), and a pair seen edge-on is infinitely far: a step of a few
// depth levels between rows is one surface, an occluding edge is none.
struct Seen
{
    const SurfaceSteps* surface = nullptr;
    const SamplingScale* scale = nullptr;

    float distance(const Vec3f& a, const Vec3f& b) const
    {
        if (!surface)
            return (a - b).norm();
        const RayStep step = surface->split(a, b);
        if (step.along > surface->allowed_along(a, b, step.across))
            return std::numeric_limits<float>::infinity();
        const float spacing = float(scale->at(0.5f * (a + b)));
        return spacing > 0.0f ? step.across / spacing : step.across;
    }
};

Contact contact(const ScanCloud& cloud, const Run& a, const Run& b, const Seen& seen)
{
    Contact c;
    const Vec3f* pos = cloud.positions.data();
    std::array<float, 9> d{};
    std::size_t n = 0;
    if (cloud.has_sample_index())
    {
        const std::uint32_t* s = cloud.sample_index.data();
        const std::uint32_t lo = std::max(s[a.first], s[b.first]);
        const std::uint32_t hi = std::min(s[a.second - 1], s[b.second - 1]);
        if (hi < lo)
            return c;
        c.overlap = double(hi - lo + 1) / double(s[b.second - 1] - s[b.first] + 1);
        for (std::size_t k = 0; k < d.size(); ++k)
        {
            const std::uint32_t want = lo + std::uint32_t((hi - lo) * k / (d.size() - 1));
            auto at = [&](const Run& r)
            {
                const auto it = std::lower_bound(s + r.first, s + r.second, want);
                return std::uint32_t(std::min<std::ptrdiff_t>(it - s, r.second - 1));
            };
            d[n++] = seen.distance(pos[at(a)], pos[at(b)]);
        }
    }
    else
    {
        const std::uint32_t len = b.second - b.first;
        std::size_t near = 0;
        for (std::size_t k = 0; k < d.size(); ++k)
        {
            const Vec3f& p = pos[b.first + std::uint32_t((len - 1) * k / (d.size() - 1))];
            float best = std::numeric_limits<float>::infinity();
            std::uint32_t at = a.first;
            for (std::uint32_t i = a.first; i < a.second; ++i)
                if (const float q = (pos[i] - p).squaredNorm(); q < best)
                    best = q, at = i;
            d[n++] = seen.distance(pos[at], p);
            // Overlap: the nearest point is not an end of a (or a is that short).
            near += (at != a.first && at + 1 != a.second) || a.second - a.first <= 2;
        }
        c.overlap = double(near) / double(d.size());
    }
    // The largest but one: a run that crosses a jump over part of its length lies apart.
    std::sort(d.begin(), d.begin() + std::ptrdiff_t(n));
    c.distance = d[n >= 2 ? n - 2 : 0];
    return c;
}

} // namespace

ScanPatches scan_patches(const ScanCloud& cloud, std::size_t min_run, std::size_t min_runs)
{
    ScanPatches out;
    std::vector<std::uint8_t> found;
    if (!cloud.has_line_breaks())
        found = find_line_breaks(cloud);
    const std::uint8_t* breaks = cloud.has_line_breaks() ? cloud.line_break.data() : found.data();

    // A few missing samples (a dropout) over which the surface goes on, about as far as the
    // samples on either side step, are bridged: the surface continues behind them.
    const Vec3f* pos = cloud.positions.data();
    auto bridged = [&](std::size_t b, std::size_t e, std::size_t i)
    {
        if (!cloud.has_sample_index() || i < b + 2 || i + 1 >= e || breaks[i - 1] || breaks[i + 1])
            return false;
        if (cloud.sample_index[i] <= cloud.sample_index[i - 1])
            return false;
        const std::uint32_t missing = cloud.sample_index[i] - cloud.sample_index[i - 1];
        if (missing > kPatchBridgeSamples)
            return false;
        const float step = 0.5f * ((pos[i - 1] - pos[i - 2]).norm() + (pos[i + 1] - pos[i]).norm());
        return (pos[i] - pos[i - 1]).norm() <= 2.0f * float(missing) * step;
    };
    // The runs of each line, between its breaks.
    const std::size_t lines = cloud.line_count();
    std::vector<std::vector<Run>> runs(lines);
    for (std::size_t k = 0; k < lines; ++k)
    {
        const auto [b, e] = cloud.line_range(k);
        std::uint32_t start = std::uint32_t(b);
        for (std::size_t i = b + 1; i <= e; ++i)
        {
            if (i < e && (!breaks[i] || bridged(b, e, i)))
                continue;
            if (i - start >= min_run)
                runs[k].emplace_back(start, std::uint32_t(i));
            else
                out.skipped_points += i - start;
            start = std::uint32_t(i);
        }
    }

    // The contacts of each run with the runs of the line before, and the typical distance (in
    // spacings across the ray when the scan is seen from its sensor).
    const std::optional<SurfaceSteps> surface = surface_steps(cloud);
    const SamplingScale scale = sampling_scale(cloud);
    const Seen seen{surface ? &*surface : nullptr, &scale};
    struct Link
    {
        std::size_t run; // in the line before
        Contact c;
    };
    std::vector<std::vector<std::vector<Link>>> links(lines);
    std::vector<double> distances;
    for (std::size_t k = 1; k < lines; ++k)
    {
        links[k].resize(runs[k].size());
        for (std::size_t j = 0; j < runs[k].size(); ++j)
            for (std::size_t i = 0; i < runs[k - 1].size(); ++i)
                if (const Contact c = contact(cloud, runs[k - 1][i], runs[k][j], seen);
                    c.overlap > 0.0)
                {
                    links[k][j].push_back({i, c});
                    distances.push_back(c.distance);
                }
    }
    if (!distances.empty())
    {
        std::nth_element(distances.begin(),
                         distances.begin() + std::ptrdiff_t(distances.size() / 2), distances.end());
        out.across = distances[distances.size() / 2];
    }
    // Seen from a sensor, kPatchJumpFactor spacings at the contact's range; else that many
    // typical distances.
    const double limit = kPatchJumpFactor * (surface ? 1.0 : out.across);

    // Patches, line by line: each run joins the patch of its best contact, if that patch is
    // still open for this line.
    std::vector<ScanPatch> all;
    std::vector<std::size_t> patch_of_prev, patch_of;
    std::vector<std::size_t> last_line; // per patch
    // An organized patch is resampled by sample index over the range of all its runs, and a
    // row shorter than that range repeats its end point: the ends of a run must lie within
    // kPatchEndShare of the range (and 3 samples) from those of the patch's first run. Other
    // patches are resampled by arc length, which takes a run a quarter as long for a stray:
    // within kPatchLengthRatio of the first run's points.
    auto alike = [&](const Run& a, const Run& b)
    {
        if (!cloud.has_sample_index()) // resampled by arc length: much shorter runs are strays
        {
            const double na = a.second - a.first, nb = b.second - b.first;
            return nb <= kPatchLengthRatio * na && na <= kPatchLengthRatio * nb;
        }
        const std::uint32_t* s = cloud.sample_index.data();
        const double range = double(s[a.second - 1] - s[a.first]) + 1.0;
        const double slack = std::max(3.0, kPatchEndShare * range);
        return std::abs(double(s[a.first]) - double(s[b.first])) <= slack &&
               std::abs(double(s[a.second - 1]) - double(s[b.second - 1])) <= slack;
    };
    for (std::size_t k = 0; k < lines; ++k)
    {
        patch_of.assign(runs[k].size(), 0);
        for (std::size_t j = 0; j < runs[k].size(); ++j)
        {
            std::size_t best = std::numeric_limits<std::size_t>::max();
            double best_overlap = 0.0;
            if (k > 0)
                for (const Link& l : links[k][j])
                    if (l.c.distance <= limit && l.c.overlap > best_overlap &&
                        last_line[patch_of_prev[l.run]] == k - 1 &&
                        alike(all[patch_of_prev[l.run]].runs.front(), runs[k][j]))
                    {
                        best = patch_of_prev[l.run];
                        best_overlap = l.c.overlap;
                    }
            if (best == std::numeric_limits<std::size_t>::max())
            {
                best = all.size();
                all.emplace_back();
                last_line.push_back(k);
            }
            all[best].runs.push_back(runs[k][j]);
            last_line[best] = k;
            patch_of[j] = best;
        }
        std::swap(patch_of_prev, patch_of);
    }
    for (ScanPatch& p : all)
    {
        if (p.runs.size() >= min_runs)
            out.patches.push_back(std::move(p));
        else
        {
            ++out.skipped_patches;
            out.skipped_points += p.points();
        }
    }
    return out;
}

} // namespace colorsurf::fit
