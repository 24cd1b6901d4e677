// SPDX-License-Identifier: MIT
#include "colorsurf/core/line_breaks.h"

#include "colorsurf/core/spacing.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace colorsurf
{

bool is_unorganized(const ScanCloud& cloud)
{
    if (cloud.line_count() > 1 || cloud.has_sample_index() || cloud.size() < 4)
        return false;
    constexpr std::size_t kMaxSamples = 20'000;
    const std::size_t stride = std::max<std::size_t>(1, (cloud.size() - 1) / kMaxSamples);
    std::vector<float> steps;
    steps.reserve((cloud.size() - 1) / stride + 1);
    for (std::size_t i = 1; i < cloud.size(); i += stride)
        steps.push_back((cloud.positions[i] - cloud.positions[i - 1]).norm());
    const auto mid = steps.begin() + std::ptrdiff_t(steps.size() / 2);
    std::nth_element(steps.begin(), mid, steps.end());
    // Copies of one point: steps and neighbours both 0, which is not more.
    return double(*mid) > kUnorganizedStepFactor * median_nearest_distance(cloud.positions);
}

std::optional<Vec3d> scanner_position(const ScanCloud& cloud)
{
    if (cloud.mode != ScanMode::Unknown || cloud.empty())
        return std::nullopt;
    const Vec3d world_origin = Vec3d::Zero();
    const BBox box = bounding_box(cloud);
    if ((world_origin.array() >= box.min.array() && world_origin.array() <= box.max.array()).all())
        return std::nullopt;
    return world_origin - cloud.origin;
}

namespace
{

bool sample_gap(const ScanCloud& cloud, std::size_t i)
{
    return cloud.has_sample_index() && cloud.sample_index[i] != cloud.sample_index[i - 1] + 1;
}

} // namespace

double RangeProfile::interpolate(float r) const
{
    if (r <= range.front())
        return value.front();
    if (r >= range.back())
        return value.back();
    const auto hi = std::size_t(std::upper_bound(range.begin(), range.end(), r) - range.begin());
    const std::size_t lo = hi - 1;
    const float t = (r - range[lo]) / (range[hi] - range[lo]);
    return double(value[lo] + t * (value[hi] - value[lo]));
}

RangeProfile make_range_profile(std::vector<std::pair<float, float>> samples, bool by_range,
                                double quantile, std::size_t bins)
{
    RangeProfile profile;
    if (samples.empty())
        return profile;
    auto median_value = [quantile](auto first, auto last)
    {
        const auto mid = first + std::ptrdiff_t(double(last - first - 1) * quantile + 0.5);
        std::nth_element(first, mid, last,
                         [](const auto& a, const auto& b) { return a.second < b.second; });
        return mid->second;
    };
    if (!by_range || samples.size() < 2 * bins)
    {
        profile.value.push_back(median_value(samples.begin(), samples.end()));
        return profile;
    }
    std::sort(samples.begin(), samples.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t k = 0; k < bins; ++k)
    {
        const auto first = samples.begin() + std::ptrdiff_t(samples.size() * k / bins);
        const auto last = samples.begin() + std::ptrdiff_t(samples.size() * (k + 1) / bins);
        const float r = (first + (last - first) / 2)->first; // sorted by range still
        const float v = median_value(first, last);
        if (!profile.range.empty() && !(r > profile.range.back()))
            continue; // ranges must increase: a bin of one range joins the one before
        profile.range.push_back(r);
        profile.value.push_back(v);
    }
    return profile;
}

SamplingScale sampling_scale(const ScanCloud& cloud)
{
    SamplingScale scale;
    if (const auto s = scanner_position(cloud))
        scale.scanner = s->cast<float>();
    constexpr std::size_t kMaxSamples = 100'000;
    const std::size_t stride = std::max<std::size_t>(1, cloud.size() / kMaxSamples);
    std::vector<std::pair<float, float>> steps;
    steps.reserve(std::min(cloud.size(), kMaxSamples + cloud.line_count()));
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        for (std::size_t i = begin + 1; i < end; i += stride)
        {
            if (sample_gap(cloud, i))
                continue;
            const Vec3f& a = cloud.positions[i - 1];
            const Vec3f& b = cloud.positions[i];
            const float range = scale.scanner ? (0.5f * (a + b) - *scale.scanner).norm() : 0.0f;
            steps.emplace_back(range, (b - a).norm());
        }
    }
    scale.along = make_range_profile(std::move(steps), bool(scale.scanner));
    return scale;
}

std::optional<Vec3d> sensor_position(const ScanCloud& cloud)
{
    const std::optional<Vec3d> scanner = scanner_position(cloud);
    if (!scanner)
        return std::nullopt;
    const Vec3f s = scanner->cast<float>();
    const std::size_t stride = std::max<std::size_t>(1, cloud.size() / 100'000);
    const Vec3f* pos = cloud.positions.data();
    Vec3d mean = Vec3d::Zero();
    for (std::size_t i = 0; i < cloud.size(); i += stride)
        mean += (pos[i] - s).normalized().cast<double>();
    if (!(mean.norm() > 0.0))
        return std::nullopt;
    const Vec3f axis = mean.normalized().cast<float>();
    const float cos_view = float(std::cos(kMaxViewAngleDeg * 3.14159265358979323846 / 180.0));
    for (std::size_t i = 0; i < cloud.size(); i += stride)
        if ((pos[i] - s).normalized().dot(axis) < cos_view)
            return std::nullopt;
    return scanner;
}

std::optional<SurfaceSteps> surface_steps(const ScanCloud& cloud)
{
    const std::optional<Vec3d> scanner = sensor_position(cloud);
    if (!scanner)
        return std::nullopt;
    SurfaceSteps steps{scanner->cast<float>(),
                       {},
                       float(std::tan(kMaxIncidenceDeg * 3.14159265358979323846 / 180.0))};
    constexpr std::size_t kMaxSamples = 100'000;
    const std::size_t stride = std::max<std::size_t>(1, cloud.size() / kMaxSamples);
    const Vec3f* pos = cloud.positions.data();
    std::vector<std::pair<float, float>> samples;
    samples.reserve(std::min(cloud.size(), kMaxSamples + cloud.line_count()));
    auto range = [&](std::size_t i) { return (pos[i] - steps.scanner).norm(); };
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        for (std::size_t i = begin + 1; i + 1 < end; i += stride)
        {
            if (sample_gap(cloud, i) || sample_gap(cloud, i + 1))
                continue;
            const float r = range(i);
            float d2 = std::abs(range(i + 1) - 2.0f * r + range(i - 1));
            // Along a row of constant depth the range itself curves by about r × the angular
            // pitch squared: below a tenth of the step (and float rounding) it counts as none.
            if (!(d2 > std::max(4e-6f * r, 0.1f * (pos[i] - pos[i - 1]).norm())))
                d2 = 0.0f;
            samples.emplace_back(r, d2);
        }
    }
    // A high quantile of all the samples: quantized depth steps at a tenth of the pixels and
    // more, while the occluding edges and spikes of a clean frame (a percent) leave it at 0.
    steps.noise = make_range_profile(std::move(samples), true, kDepthNoiseQuantile);
    // And at most a few spacings there: noise that large is no surface to follow.
    const SamplingScale scale = sampling_scale(cloud);
    for (std::size_t b = 0; b < steps.noise.value.size(); ++b)
    {
        const float r = steps.noise.range.empty() ? 0.0f : steps.noise.range[b];
        const float cap = float(kDepthNoiseMaxSpacings * scale.along.at(r));
        steps.noise.value[b] = std::min(steps.noise.value[b], cap);
    }
    return steps;
}

void local_roughness(const Vec3f* points, std::size_t n, std::size_t half_window, float* out)
{
    // Prefix sums of the chord heights: any window's mean is two lookups.
    std::vector<double> prefix(n + 1, 0.0);
    for (std::size_t j = 0; j < n; ++j)
    {
        double h = 0.0;
        if (j > 0 && j + 1 < n)
        {
            const Vec3f& a = points[j - 1];
            const Vec3f chord = points[j + 1] - a;
            const float c2 = chord.squaredNorm();
            if (c2 > 0.0f)
                h = std::sqrt(double((points[j] - a).cross(chord).squaredNorm() / c2));
        }
        prefix[j + 1] = prefix[j] + h;
    }
    for (std::size_t j = 0; j < n; ++j)
    {
        const std::size_t lo = j > half_window ? j - half_window : 0;
        const std::size_t hi = std::min(n, j + half_window + 1);
        out[j] = float((prefix[hi] - prefix[lo]) / double(hi - lo));
    }
}

std::vector<std::uint8_t> find_line_breaks(const ScanCloud& cloud)
{
    std::vector<std::uint8_t> breaks(cloud.size(), 0);
    if (cloud.line_count() < 2 && !cloud.has_sample_index())
        return breaks; // an unorganized cloud has no lines to break
    // Far from unit scale the squares below leave float's range: the breaks of the scan seen at
    // unit scale (exact: a power of two), which are those of the scan in any unit.
    if (const double s = unit_scale(cloud); s != 1.0)
        return find_line_breaks(scaled(cloud, s));
    const SamplingScale scale = sampling_scale(cloud);
    const std::optional<SurfaceSteps> surface = surface_steps(cloud);
    const float factor = float(kBreakSpacingFactor);
    const Vec3f* pos = cloud.positions.data();
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, cloud.line_count(), 16),
        [&](const tbb::blocked_range<std::size_t>& lines)
        {
            std::vector<float> step;
            for (std::size_t k = lines.begin(); k != lines.end(); ++k)
            {
                const auto [b, e] = cloud.line_range(k);
                if (e - b < 2)
                    continue;
                // step[i - b] = |p_i - p_i-1|, i in (b, e).
                step.resize(e - b);
                step[0] = 0.0f;
                for (std::size_t i = b + 1; i < e; ++i)
                    step[i - b] = (pos[i] - pos[i - 1]).norm();
                float scale_before = float(scale.at(pos[b]));
                for (std::size_t i = b + 1; i < e; ++i)
                {
                    const float scale_here = float(scale.at(pos[i]));
                    const float model = std::max(scale_before, scale_here);
                    scale_before = scale_here;
                    if (sample_gap(cloud, i))
                    {
                        breaks[i] = 1;
                        continue;
                    }
                    const float length = step[i - b];
                    // In a scanner's frame a step is judged across the ray by the
                    // spacing, along it by the surface it could be.
                    const RayStep ray =
                        surface ? surface->split(pos[i - 1], pos[i]) : RayStep{0.0f, length};
                    const bool edge_on = surface && ray.along > surface->allowed_along(
                                                                    pos[i - 1], pos[i], ray.across);
                    if (ray.across <= factor * model && (!edge_on || length <= factor * model))
                        continue; // the usual case: no need for the local median
                    std::array<float, 8> around{};
                    std::size_t n = 0;
                    for (std::size_t j = std::max(b + 1, i > 4 ? i - 4 : 0); j < std::min(e, i + 5);
                         ++j)
                        if (j != i)
                            around[n++] = step[j - b];
                    float local = model;
                    if (n > 0)
                    {
                        std::nth_element(around.begin(), around.begin() + n / 2,
                                         around.begin() + n);
                        local = std::max(local, around[n / 2]);
                    }
                    // A surface seen at grazing incidence makes steps alike
                    // all along: only a step unlike those around it is a jump.
                    if (ray.across <= factor * local && (!edge_on || length <= factor * local))
                        continue;
                    const float reach = factor * local;
                    // A spike goes out and comes back: some point before the step is
                    // within reach of some point after it, other than the step's own
                    // ends.
                    bool returns = false;
                    const std::size_t lo = i >= b + kBreakReturnSteps ? i - kBreakReturnSteps : b;
                    const std::size_t hi = std::min(e - 1, i + kBreakReturnSteps - 1);
                    for (std::size_t a = lo; a < i && !returns; ++a)
                        for (std::size_t c = i; c <= hi && !returns; ++c)
                            if (!(a == i - 1 && c == i))
                                returns = (pos[c] - pos[a]).squaredNorm() <= reach * reach;
                    breaks[i] = !returns;
                }
            }
        });
    return breaks;
}

void ensure_line_breaks(ScanCloud& cloud)
{
    if (!cloud.has_line_breaks())
        cloud.line_break = find_line_breaks(cloud);
}

} // namespace colorsurf
