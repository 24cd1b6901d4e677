// SPDX-License-Identifier: MIT
#include "colorsurf/scan/smooth.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/core/progress_counter.h"
#include "colorsurf/fit/basis.h"
#include "colorsurf/fit/evaluate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <vector>

namespace colorsurf::scan
{

SmoothParams resolve(const SmoothParams& params, const ScanCloud& cloud)
{
    SmoothParams p = params;
    check_param_limits(p, "SmoothParams");
    if (p.filter == SmoothFilter::Gaussian && p.anti_shrink && !(p.mu < -p.lambda))
        throw InvalidParameter("SmoothParams.mu must be < -lambda (" + readable_number(-p.lambda) +
                               ") for anti-shrink, not " + readable_number(p.mu));
    if (p.sigma == 0.0)
        p.sigma = p.window / 4.0;
    (void)cloud;
    return p;
}

namespace
{

float median3(float a, float b, float c)
{
    return std::max(std::min(a, b), std::min(std::max(a, b), c));
}

// The median of five without branches: sort the pairs (a, b) and (c, d); the lower of the two
// pair minima has at most one value below it, so it is not the median and drops out. Of the four
// left the median is the second smallest, which a second such step picks.
float median5(float a, float b, float c, float d, float e)
{
    const float lo1 = std::min(a, b), hi1 = std::max(a, b);
    const float lo2 = std::min(c, d), hi2 = std::max(c, d);
    // Drop min(lo1, lo2); left: the other pair (lo, hi), the dropped one's partner x, and e.
    const bool first = lo1 < lo2;
    const float lo = first ? lo2 : lo1, hi = first ? hi2 : hi1;
    const float x = first ? hi1 : hi2;
    const float lo3 = std::min(x, e), hi3 = std::max(x, e);
    // Two sorted pairs (lo, hi) and (lo3, hi3): the second smallest of the four.
    return lo < lo3 ? std::min(hi, lo3) : std::min(lo, hi3);
}

// The per-coordinate median of the m = 2h + 1 points from `in`; scratch has room for m.
Vec3f median_of(const Vec3f* in, std::size_t h, float* scratch)
{
    if (h == 1)
        return {median3(in[0].x(), in[1].x(), in[2].x()), median3(in[0].y(), in[1].y(), in[2].y()),
                median3(in[0].z(), in[1].z(), in[2].z())};
    if (h == 2)
    {
        Vec3f out;
        for (int a = 0; a < 3; ++a)
            out[a] = median5(in[0][a], in[1][a], in[2][a], in[3][a], in[4][a]);
        return out;
    }
    const std::size_t m = 2 * h + 1;
    Vec3f out;
    for (int a = 0; a < 3; ++a)
    {
        for (std::size_t j = 0; j < m; ++j)
            scratch[j] = in[j][a];
        std::nth_element(scratch, scratch + h, scratch + m);
        out[a] = scratch[h];
    }
    return out;
}

// One pass of the filter over the piece [0, n) of `in`, written to `out`; ends copied.
void filter_piece(const Vec3f* in, Vec3f* out, std::size_t n, const SmoothParams& p,
                  const std::vector<float>& weights)
{
    const std::size_t half = p.window / 2;
    out[0] = in[0];
    out[n - 1] = in[n - 1];
    std::vector<float> scratch(p.filter == SmoothFilter::Median ? p.window : 0);
    for (std::size_t i = 1; i + 1 < n; ++i)
    {
        const std::size_t h = std::min({half, i, n - 1 - i}); // symmetric near the ends
        if (p.filter == SmoothFilter::Median)
        {
            out[i] = median_of(in + (i - h), h, scratch.data());
            continue;
        }
        Vec3f sum = Vec3f::Zero();
        float wsum = 0;
        for (std::size_t j = i - h; j <= i + h; ++j)
        {
            const float w = p.filter == SmoothFilter::Mean ? 1.0f : weights[j + half - i];
            sum += w * in[j];
            wsum += w;
        }
        out[i] = sum / wsum;
    }
}

// B-spline smoothing of the piece [0, n) (thesis 4.1.3): a least-squares fit with fewer
// control points, ends interpolated, evaluated at each point's parameter. A point repeating the
// one before shares its parameter and so its new place. A piece with too few distinct points
// for a fit smaller than an interpolation is left as it is.
void bspline_piece(Vec3f* pts, std::size_t n, const SmoothParams& p, std::vector<Vec3d>& distinct,
                   std::vector<std::uint32_t>& of)
{
    distinct.clear();
    of.resize(n);
    for (std::size_t i = 0; i < n; ++i)
    {
        if (i == 0 || pts[i] != pts[i - 1])
            distinct.push_back(pts[i].cast<double>());
        of[i] = std::uint32_t(distinct.size() - 1);
    }
    const fit::CurveFitParams params{.degree = p.degree, .control_points = p.control_points};
    if (distinct.size() < std::size_t(p.degree) + 2 ||
        fit::control_count(params, distinct.size()) >= distinct.size())
        return;
    fit::CurveFit f;
    try
    {
        f = fit::fit_curve(distinct, params);
    }
    catch (const InvalidInput&)
    {
        return; // a degenerate piece (the system is singular): nothing to smooth it with
    }
    for (std::size_t i = 0; i < n; ++i)
        pts[i] = fit::evaluate(f.curve, f.params[of[i]]).cast<float>();
    // The ends exactly as they were (the fit interpolates them up to rounding).
    pts[0] = distinct.front().cast<float>();
    pts[n - 1] = distinct.back().cast<float>();
}

} // namespace

SmoothParams smooth_lines(ScanCloud& cloud, const SmoothParams& params, const Progress* progress)
{
    const SmoothParams p = resolve(params, cloud);
    detail::ProgressCounter counter(progress, "smooth_lines", cloud.size());
    std::vector<float> weights(p.window);
    const int half = static_cast<int>(p.window / 2);
    for (int j = -half; j <= half; ++j)
        weights[static_cast<std::size_t>(j + half)] =
            // j / sigma first: sigma * sigma underflows to 0 below 1e-154 (0 / 0 at j = 0).
            static_cast<float>(std::exp(-0.5 * (j / p.sigma) * (j / p.sigma)));
    // Pieces end at line breaks (carried from the raw scan, else found now), or at any jump
    // longer than a max_gap that the caller gave.
    std::vector<std::uint8_t> found;
    if (!cloud.has_line_breaks())
        found = find_line_breaks(cloud);
    const std::uint8_t* breaks = cloud.has_line_breaks() ? cloud.line_break.data() : found.data();
    const float gap2 = p.max_gap > 0.0 ? static_cast<float>(p.max_gap * p.max_gap)
                                       : std::numeric_limits<float>::infinity();
    const bool taubin = p.filter == SmoothFilter::Gaussian && p.anti_shrink;

    tbb::enumerable_thread_specific<std::vector<Vec3f>> buffers;
    tbb::enumerable_thread_specific<std::pair<std::vector<Vec3d>, std::vector<std::uint32_t>>>
        fit_buffers;
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, cloud.line_count(), 16),
        [&](const tbb::blocked_range<std::size_t>& lines)
        {
            std::vector<Vec3f>& tmp = buffers.local();
            for (std::size_t k = lines.begin(); k != lines.end(); ++k)
            {
                const auto [begin, end] = cloud.line_range(k);
                std::size_t a = begin;
                while (a < end)
                {
                    // The piece [a, b): no line break, no jump longer than max_gap.
                    std::size_t b = a + 1;
                    while (b < end && !breaks[b] &&
                           (cloud.positions[b] - cloud.positions[b - 1]).squaredNorm() <= gap2)
                        ++b;
                    const std::size_t n = b - a;
                    if (n >= 3 && p.filter == SmoothFilter::BSpline)
                    {
                        auto& [distinct, of] = fit_buffers.local();
                        for (std::uint32_t it = 0; it < p.iterations; ++it)
                            bspline_piece(cloud.positions.data() + a, n, p, distinct, of);
                    }
                    else if (n >= 3)
                    {
                        Vec3f* pts = cloud.positions.data() + a;
                        tmp.resize(n);
                        for (std::uint32_t it = 0; it < p.iterations; ++it)
                        {
                            filter_piece(pts, tmp.data(), n, p, weights);
                            if (!taubin)
                            {
                                std::copy(tmp.begin(), tmp.end(), pts);
                                continue;
                            }
                            // λ step towards the smoothed position, then μ step back (no shrink).
                            for (std::size_t i = 0; i < n; ++i)
                                tmp[i] = pts[i] + float(p.lambda) * (tmp[i] - pts[i]);
                            std::copy(tmp.begin(), tmp.end(), pts);
                            filter_piece(pts, tmp.data(), n, p, weights);
                            for (std::size_t i = 0; i < n; ++i)
                                pts[i] = pts[i] + float(p.mu) * (tmp[i] - pts[i]);
                        }
                    }
                    a = b;
                }
            }
            counter.add(cloud.line_offsets[lines.end()] - cloud.line_offsets[lines.begin()]);
        });
    counter.finish();
    return p;
}

} // namespace colorsurf::scan
