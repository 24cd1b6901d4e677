// SPDX-License-Identifier: MIT
#include "colorsurf/core/depth_buffer.h"

#include <limits>
#include <memory>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <utility>

namespace colorsurf
{

Projector::Projector(const Camera& camera, const Vec3d& origin)
{
    Mat4d shift = Mat4d::Identity();
    shift.block<3, 1>(0, 3) = origin;
    const Mat4d view = camera.view * shift;
    const Mat4d clip = camera.projection * view;
    const double half_w = 0.5 * camera.viewport[2];
    const double half_h = 0.5 * camera.viewport[3];
    window_h = clip;
    window_h.row(0) = half_w * clip.row(0) + (camera.viewport[0] + half_w) * clip.row(3);
    window_h.row(1) = half_h * clip.row(1) + (camera.viewport[1] + half_h) * clip.row(3);
    eye_depth = -view.row(2).transpose();
    // Window x = half_w * P00 * x_eye / w + ..., so one pixel spans 2 w / (width * P00) in
    // eye space (w = depth for gluPerspective, 1 for glOrtho); the finer axis counts.
    const double scale = std::max(camera.viewport[2] * std::abs(camera.projection(0, 0)),
                                  camera.viewport[3] * std::abs(camera.projection(1, 1)));
    pixel_per_w = scale > 0.0 ? 2.0 / scale : 0.0;
}

namespace
{

// Why a square may lie kSlopeFactor x slope x distance in front of a point of its own surface:
// near its silhouette every smooth surface folds like depth = -c sqrt(d), d the screen distance
// to the silhouette. A point at d_p seen past a neighbour at d_q > d_p lies
// c (sqrt(d_q) - sqrt(d_p)) behind it: at most twice the neighbour's tangent slope
// c / (2 sqrt(d_q)) times their distance d_q - d_p. A point of the hidden side at d_p lies
// c (sqrt(d_q) + sqrt(d_p)) behind, more than that, so factor 2 tells the two sides apart
// wherever d_p > 0. The slope estimate (find_slopes) is a secant to a nearer neighbour, less than
// the tangent: 2.25 makes up for it. Measured on a sphere 120 pixels in radius
// (tests/scan/select_test.cpp): every front point whose facing (cosine of normal and view) is
// over 0.03 is selected, and no hidden one below -0.025 (point_size >= 3; -0.07 with squares of
// one pixel). A flat surface has no slope: its squares tolerate `base` alone, and a gap of a few
// point spacings behind it stays hidden.
constexpr double kSlopeFactor = 2.25;
// Slopes are depth differences over at least one pixel of screen distance, so that depth noise
// between points a fraction of a pixel apart does not make a flat surface steep.
constexpr float kMinSlopeDistance = 1.0f;
// The near edge of a surface: a square whose steepest rise to a deeper neighbour is steeper than
// its steepest descent, with nothing at all beyond it on the far side, takes that rise as its
// slope, so that a grazing floor's nearest row does not hide the rows behind it. Rises over
// tan(87 degrees) pixel widths per pixel are taken for another surface, not a slope.
constexpr double kMaxEdgeSlope = 19.08;

constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

float depth_of(std::uint64_t key)
{
    return detail::key_depth(static_cast<std::uint32_t>(key >> 32));
}

float x_of(std::uint64_t key) // within the pixel, [0, 1)
{
    return static_cast<float>(static_cast<std::uint32_t>(key >> 16) & 0xffffu) * (1.0f / 65536);
}

float y_of(std::uint64_t key)
{
    return static_cast<float>(static_cast<std::uint32_t>(key) & 0xffffu) * (1.0f / 65536);
}

// Pixels [c0, c1] of rows first..last decoded for one task: each point's position relative to
// the rectangle, its depth (NaN where the pixel is empty, which no comparison passes) and, when
// given, its slope. The range may reach beyond the rectangle, where all is empty, so that the
// loops over windows, which meet every pixel many times, read plain floats without bounds checks.
struct DecodedRows
{
    int first = 0;
    int c0 = 0;
    int columns = 0;
    std::vector<float> x;
    std::vector<float> y;
    std::vector<float> z;
    std::vector<float> slope;

    DecodedRows(const std::vector<std::uint64_t>& keys, const float* slopes, int width, int height,
                int first_, int last, int c0_, int c1)
        : first(first_)
        , c0(c0_)
        , columns(c1 - c0_ + 1)
    {
        const std::size_t n = static_cast<std::size_t>(last - first + 1) * columns;
        x.assign(n, 0.0f);
        y.assign(n, 0.0f);
        z.assign(n, std::numeric_limits<float>::quiet_NaN());
        if (slopes)
            slope.assign(n, 0.0f);
        for (int r = std::max(0, first); r <= std::min(height - 1, last); ++r)
            for (int c = std::max(0, c0); c <= std::min(width - 1, c1); ++c)
            {
                const std::size_t p = static_cast<std::size_t>(r) * width + c;
                if (keys[p] == kEmpty)
                    continue;
                const std::size_t i = at(c, r);
                x[i] = static_cast<float>(c) + x_of(keys[p]);
                y[i] = static_cast<float>(r) + y_of(keys[p]);
                z[i] = depth_of(keys[p]);
                if (slopes)
                    slope[i] = slopes[p];
            }
    }
    std::size_t at(int column, int row) const
    {
        return static_cast<std::size_t>(row - first) * columns + (column - c0);
    }
    bool filled(std::size_t i) const { return z[i] == z[i]; } // not NaN
};

} // namespace

VisibilityBuffer::VisibilityBuffer(const Camera& camera, int point_size, const PixelRect& rect,
                                   const Tolerance& tolerance)
    : origin_x_(camera.viewport[0] + rect.x0)
    , origin_y_(camera.viewport[1] + rect.y0)
    // Clip w = P30 x + P31 y + P32 z + P33 in eye space, and the eye depth is -z: affine in the
    // depth when P30 = P31 = 0, as for every gluPerspective, glFrustum and glOrtho camera.
    , w_per_depth_(-camera.projection(3, 2))
    , w_at_eye_(camera.projection(3, 3))
    , pixel_per_w_(Projector(camera, Vec3d::Zero()).pixel_per_w)
    , rect_(rect)
    , size_(point_size)
    , tolerance_(tolerance)
    , keys_(static_cast<std::size_t>(std::max(rect.width, 0)) *
                static_cast<std::size_t>(std::max(rect.height, 0)),
            kEmpty)
{
}

void VisibilityBuffer::finish()
{
    // Written within the rows' spans only, and only read there: no need to clear them.
    if (tolerance_.follow_slope)
        slopes_ = std::make_unique_for_overwrite<float[]>(keys_.size());
    bounds_ = std::make_unique_for_overwrite<float[]>(2 * keys_.size());
    spans_.assign(static_cast<std::size_t>(std::max(rect_.height, 0)), {rect_.width, -1});
    // Each pass takes blocks of rows; the latter two decode the pixels their windows reach once.
    auto rows = [&](auto&& pass)
    {
        tbb::parallel_for(tbb::blocked_range<int>(0, rect_.height, 16),
                          [&](const tbb::blocked_range<int>& r) { pass(r.begin(), r.end()); });
    };
    rows([&](int y0, int y1) { find_spans(y0, y1); });
    if (tolerance_.follow_slope)
        rows([&](int y0, int y1) { find_slopes(y0, y1); });
    rows([&](int y0, int y1) { find_bounds(y0, y1); });
}

// Each row's first and last pixel that holds a point, so that the passes below skip empty space.
void VisibilityBuffer::find_spans(int y0, int y1)
{
    const std::size_t width = static_cast<std::size_t>(rect_.width);
    for (int y = y0; y < y1; ++y)
    {
        auto& span = spans_[static_cast<std::size_t>(y)];
        const std::uint64_t* row = &keys_[static_cast<std::size_t>(y) * width];
        for (int x = 0; x < rect_.width; ++x)
            if (row[x] != kEmpty)
                span = {std::min(span.first, x), x};
    }
}

// The columns rows y0..y1 - 1 hold points in, widened by `reach` (lo > hi: none).
std::pair<int, int> VisibilityBuffer::columns(int y0, int y1, int reach) const
{
    int lo = rect_.width;
    int hi = -1;
    for (int y = y0; y < y1; ++y)
    {
        lo = std::min(lo, spans_[static_cast<std::size_t>(y)].first);
        hi = std::max(hi, spans_[static_cast<std::size_t>(y)].second);
    }
    if (lo > hi)
        return {0, -1};
    return {lo - reach, hi + reach};
}

// The slope of each point of rows y0..y1 - 1: the steepest descent to a nearer point within the
// reach of its square and one pixel more (deeper points never count: a back surface seen through
// the gaps of a sparse front is no slope of the front), or at a near edge the steepest rise (see
// kMaxEdgeSlope).
void VisibilityBuffer::find_slopes(int y0, int y1)
{
    const int full_reach = size_ / 2 + 1;
    // Where all 8 pixels around hold a point the cloud is dense there: 2 pixels all round give
    // as good slopes as the square's whole reach (the same margins in the tests) at a fraction
    // of the cost for large sizes, and such a point is taken for no edge.
    const int dense_reach = std::min(full_reach, 2);
    const int width = rect_.width;
    const auto [c0, c1] = columns(y0, y1, full_reach);
    if (c0 > c1)
        return;
    const DecodedRows rows(keys_, nullptr, width, rect_.height, y0 - full_reach,
                           y1 - 1 + full_reach, c0, c1);
    constexpr float kMin2 = kMinSlopeDistance * kMinSlopeDistance;
    // The squared slope from point (qx, qy, qz) to the one at index i: dz |dz| / m2, dz its
    // depth above this one (> 0: nearer), m2 the squared distance but at least kMinSlopeDistance
    // squared. An empty pixel (NaN) and the point itself (0) are neither a descent nor a rise.
    auto slope2 = [&](float qx, float qy, float qz, std::size_t i, float& d2)
    {
        const float dx = rows.x[i] - qx;
        const float dy = rows.y[i] - qy;
        d2 = dx * dx + dy * dy;
        const float dz = qz - rows.z[i];
        return dz * std::abs(dz) / (d2 > kMin2 ? d2 : kMin2);
    };
    std::vector<float> descent;
    std::vector<float> inverse; // 1 / m2 per pixel of the row, for one window offset
    for (int y = y0; y < y1; ++y)
    {
        const auto [first, last] = spans_[static_cast<std::size_t>(y)];
        if (first > last)
            continue;
        const int n = last - first + 1;
        const float* qx = &rows.x[rows.at(first, y)];
        const float* qy = &rows.y[rows.at(first, y)];
        const float* qz = &rows.z[rows.at(first, y)];
        descent.assign(static_cast<std::size_t>(n), 0.0f);
        inverse.resize(static_cast<std::size_t>(n));
        float* down = descent.data();
        float* inv = inverse.data();
        // The descents within dense_reach for the whole row, one window offset at a time, in
        // loops simple enough to vectorize.
        for (int oy = -dense_reach; oy <= dense_reach; ++oy)
            for (int ox = -dense_reach; ox <= dense_reach; ++ox)
            {
                const std::size_t i0 = rows.at(first + ox, y + oy);
                const float* nx = &rows.x[i0];
                const float* ny = &rows.y[i0];
                const float* nz = &rows.z[i0];
                for (int k = 0; k < n; ++k)
                {
                    const float dx = nx[k] - qx[k];
                    const float dy = ny[k] - qy[k];
                    const float d2 = dx * dx + dy * dy;
                    inv[k] = d2 > kMin2 ? d2 : kMin2;
                }
                for (int k = 0; k < n; ++k)
                    inv[k] = 1.0f / inv[k];
                for (int k = 0; k < n; ++k)
                {
                    const float dz = qz[k] - nz[k];
                    const float s2 = dz * std::abs(dz) * inv[k];
                    down[k] = s2 > down[k] ? s2 : down[k];
                }
            }
        for (int k = 0; k < n; ++k)
        {
            const int x = first + k;
            if (!rows.filled(rows.at(x, y)))
                continue;
            bool dense = true;
            for (int oy = -1; oy <= 1; ++oy)
                for (int ox = -1; ox <= 1; ++ox)
                    dense = dense && rows.filled(rows.at(x + ox, y + oy));
            float slope_2 = descent[static_cast<std::size_t>(k)];
            if (!dense)
            {
                // The rest of the reach, and the steepest rise (over at most kMaxEdgeSlope pixel
                // widths at this depth: more is another surface) with its first neighbour.
                const auto cap = static_cast<float>(kMaxEdgeSlope * pixel_per_w_ *
                                                    std::abs(w_per_depth_ * qz[k] + w_at_eye_));
                const float cap2 = cap * cap;
                float rise_2 = 0.0f;
                float rise_x = 0.0f;
                float rise_y = 0.0f;
                for (int oy = -full_reach; oy <= full_reach; ++oy)
                    for (int ox = -full_reach; ox <= full_reach; ++ox)
                    {
                        const std::size_t i = rows.at(x + ox, y + oy);
                        float d2 = 0.0f;
                        const float s2 = slope2(qx[k], qy[k], qz[k], i, d2);
                        slope_2 = std::max(slope_2, s2);
                        if (d2 > 0.0f && -s2 > rise_2 && -s2 <= cap2)
                        {
                            rise_2 = -s2;
                            rise_x = rows.x[i] - qx[k];
                            rise_y = rows.y[i] - qy[k];
                        }
                    }
                if (rise_2 > slope_2)
                {
                    // A near edge only when nothing at all lies within 45 degrees of the
                    // direction opposite the steepest rise: inside a surface, or at an
                    // occluder's edge, its own points do.
                    const float rise_d2 = rise_x * rise_x + rise_y * rise_y;
                    bool far_side = false;
                    for (int oy = -full_reach; oy <= full_reach && !far_side; ++oy)
                        for (int ox = -full_reach; ox <= full_reach; ++ox)
                        {
                            const std::size_t i = rows.at(x + ox, y + oy);
                            const float dx = rows.x[i] - qx[k];
                            const float dy = rows.y[i] - qy[k];
                            const float along = -(dx * rise_x + dy * rise_y);
                            far_side =
                                far_side || (rows.filled(i) && along > 0.0f &&
                                             2.0f * along * along > (dx * dx + dy * dy) * rise_d2);
                        }
                    if (!far_side)
                        slope_2 = rise_2;
                }
            }
            slopes_[static_cast<std::size_t>(y) * width + x] = std::sqrt(slope_2);
        }
    }
}

// The squares covering pixel (px, py) are those of the points in pixels up to size / 2 away; an
// even size covers size of the size + 1 pixels around its point, by the half of the pixel it
// lies in. Calls f(qx, qy, key) for each until it returns true, the pixel's own first; returns
// whether one did.
template <class F>
bool VisibilityBuffer::any_cover(int px, int py, F&& f) const
{
    const int reach = size_ / 2;
    const bool even = size_ % 2 == 0;
    const std::size_t width = static_cast<std::size_t>(rect_.width);
    auto visit = [&](int qx, int qy)
    {
        const std::uint64_t key = keys_[static_cast<std::size_t>(qy) * width + qx];
        if (key == kEmpty)
            return false;
        if (even && (px - qx == (x_of(key) < 0.5f ? reach : -reach) ||
                     py - qy == (y_of(key) < 0.5f ? reach : -reach)))
            return false;
        return f(qx, qy, key);
    };
    if (visit(px, py))
        return true;
    for (int qy = std::max(0, py - reach); qy <= std::min(rect_.height - 1, py + reach); ++qy)
        for (int qx = std::max(0, px - reach); qx <= std::min(rect_.width - 1, px + reach); ++qx)
            if ((qx != px || qy != py) && visit(qx, qy))
                return true;
    return false;
}

// Per pixel of rows y0..y1 - 1, the depths below which a point there is visible wherever it
// lies in the pixel, and above which it is hidden wherever it lies: most points are decided by
// these two alone. An empty pixel gets -infinity twice: nothing is visible there. Row by row,
// one covering offset after the other, as find_slopes().
void VisibilityBuffer::find_bounds(int y0, int y1)
{
    const int reach = size_ / 2;
    const bool even = size_ % 2 == 0;
    const int width = rect_.width;
    const auto [c0, c1] = columns(y0, y1, reach);
    if (c0 > c1)
        return;
    const DecodedRows rows(keys_, tolerance_.follow_slope ? slopes_.get() : nullptr, width,
                           rect_.height, y0 - reach, y1 - 1 + reach, c0, c1);
    const auto base = static_cast<float>(tolerance_.base);
    const auto factor = static_cast<float>(tolerance_.follow_slope ? kSlopeFactor : 0.0);
    constexpr float kInf = std::numeric_limits<float>::infinity();
    constexpr float kHalfDiagonal = 0.70710678f; // of a pixel, from its centre
    constexpr float kHalfTie = 1e-3f;
    std::vector<float> lower;
    std::vector<float> upper;
    // Without the slope term, zeros stand in for the slopes.
    const std::vector<float> no_slopes(rows.slope.empty() ? rows.z.size() : 0, 0.0f);
    const float* slope_of = rows.slope.empty() ? no_slopes.data() : rows.slope.data();
    for (int y = y0; y < y1; ++y)
    {
        // Named, not bound: the lambda below uses them (clang 14 cannot capture bindings).
        const int first = spans_[static_cast<std::size_t>(y)].first;
        const int last = spans_[static_cast<std::size_t>(y)].second;
        if (first > last)
            continue;
        const int n = last - first + 1;
        lower.assign(static_cast<std::size_t>(n), kInf);
        upper.assign(static_cast<std::size_t>(n), kInf);
        float* lows = lower.data();
        float* highs = upper.data();
        // One covering offset at a time over the whole row; the loop is written twice, for odd
        // and for even sizes, so that each vectorizes.
        auto offsets = [&](auto even_size)
        {
            for (int oy = -reach; oy <= reach; ++oy)
                for (int ox = -reach; ox <= reach; ++ox)
                {
                    // The square of the point at offset (ox, oy) covers this pixel unless, with
                    // an even size, it lies in the far half of its own pixel (see any_cover()):
                    // at offset -reach it must lie in the right half, at +reach in the left one.
                    // The decoded positions are floats: within kHalfTie of the middle a square
                    // counts for the lower bound and not for the upper one.
                    const auto side_x =
                        static_cast<float>(ox == -reach ? 1 : (ox == reach ? -1 : 0));
                    const auto side_y =
                        static_cast<float>(oy == -reach ? 1 : (oy == reach ? -1 : 0));
                    const std::size_t i0 = rows.at(first + ox, y + oy);
                    const float* px = &rows.x[i0];
                    const float* py = &rows.y[i0];
                    const float* pz = &rows.z[i0];
                    const float* ps = &slope_of[i0];
                    for (int k = 0; k < n; ++k)
                    {
                        // The point relative to this pixel's centre.
                        const float cx = px[k] - static_cast<float>(first + k) - 0.5f;
                        const float cy = py[k] - static_cast<float>(y) - 0.5f;
                        const float centre = std::sqrt(cx * cx + cy * cy);
                        const float z = pz[k] + base;
                        const float k_slope = factor * ps[k];
                        // Every point of the pixel lies within half its diagonal of its centre.
                        const float near = centre - kHalfDiagonal;
                        const float lo = z + k_slope * (near > 0.0f ? near : 0.0f);
                        const float hi = z + k_slope * (centre + kHalfDiagonal);
                        // A NaN (an empty pixel) changes nothing.
                        if constexpr (decltype(even_size)::value)
                        {
                            // Signed distance from the middle of its own pixel, towards this one.
                            const float to_x = (cx - static_cast<float>(ox)) * side_x;
                            const float to_y = (cy - static_cast<float>(oy)) * side_y;
                            const bool maybe = ((side_x == 0.0f) | (to_x > -kHalfTie)) &
                                               ((side_y == 0.0f) | (to_y > -kHalfTie));
                            const bool surely = ((side_x == 0.0f) | (to_x > kHalfTie)) &
                                                ((side_y == 0.0f) | (to_y > kHalfTie));
                            lows[k] = (maybe & (lo < lows[k])) ? lo : lows[k];
                            highs[k] = (surely & (hi < highs[k])) ? hi : highs[k];
                        }
                        else
                        {
                            lows[k] = lo < lows[k] ? lo : lows[k];
                            highs[k] = hi < highs[k] ? hi : highs[k];
                        }
                    }
                }
        };
        if (even)
            offsets(std::true_type{});
        else
            offsets(std::false_type{});
        for (int k = 0; k < n; ++k)
        {
            const std::size_t p = static_cast<std::size_t>(y) * width + (first + k);
            float lo = -kInf;
            float hi = -kInf;
            if (rows.filled(rows.at(first + k, y)))
            {
                // Widened by a few rounding errors, so that what the bounds decide, visible()'s
                // own test (in double) would decide the same way.
                lo = lower[static_cast<std::size_t>(k)];
                hi = upper[static_cast<std::size_t>(k)];
                const float slack = 4.0f * std::numeric_limits<float>::epsilon() *
                                    (std::abs(lo) + std::abs(hi) + base);
                lo -= slack;
                hi += slack;
            }
            bounds_[2 * p] = lo;
            bounds_[2 * p + 1] = hi;
        }
    }
}

bool VisibilityBuffer::visible_near(const Vec2d& window, float depth, int px, int py) const
{
    const double wx = window.x() - origin_x_;
    const double wy = window.y() - origin_y_;
    const double z = depth;
    const double factor2 = kSlopeFactor * kSlopeFactor;
    const std::size_t width = static_cast<std::size_t>(rect_.width);
    return !any_cover(px, py,
                      [&](int qx, int qy, std::uint64_t key)
                      {
                          const double behind = z - double(depth_of(key)) - tolerance_.base;
                          if (behind <= 0.0)
                              return false;
                          if (!tolerance_.follow_slope)
                              return true;
                          const double dx = wx - (qx + double(x_of(key)));
                          const double dy = wy - (qy + double(y_of(key)));
                          const double slope = slopes_[static_cast<std::size_t>(qy) * width + qx];
                          return behind * behind > factor2 * slope * slope * (dx * dx + dy * dy);
                      });
}

} // namespace colorsurf
