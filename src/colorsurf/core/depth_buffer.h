// SPDX-License-Identifier: MIT
// Camera projection of many points at once, a CPU depth buffer of them, and the depth test of
// "visible only" against the surface they draw (SPEC §2, §11).
#pragma once

#include "colorsurf/core/camera.h"
#include "colorsurf/core/types.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace colorsurf
{
namespace detail
{

// Depth keys: a float's bits reordered so that unsigned order is numeric order (negative depths
// occur with orthographic cameras), which lets the buffer take an atomic integer minimum.
inline std::uint32_t depth_key(float depth)
{
    const auto bits = std::bit_cast<std::uint32_t>(depth);
    return (bits & 0x8000'0000u) ? ~bits : bits | 0x8000'0000u;
}

inline float key_depth(std::uint32_t key)
{
    return std::bit_cast<float>((key & 0x8000'0000u) ? key & 0x7fff'ffffu : ~key);
}

constexpr std::uint32_t kEmptyKey = 0xffff'ffffu; // above every finite depth's key

template <class Key>
void atomic_min(Key& slot, Key key)
{
    std::atomic_ref<Key> ref(slot);
    Key current = ref.load(std::memory_order_relaxed);
    while (key < current && !ref.compare_exchange_weak(current, key, std::memory_order_relaxed))
    {
    }
}

} // namespace detail

/// World point (relative to the cloud's origin) to window x, y and eye-space depth, in one 4x4
/// product: rows 0 and 1 carry the viewport transform times clip w, row 2 is the clip z (for the
/// near/far test), row 3 clip w; the eye depth is one more dot product.
struct Projector
{
    Mat4d window_h;  // (x_win * w, y_win * w, z_clip, w)
    Vec4d eye_depth; // -(view * translate(origin)).row(2): distance along the view direction
    double pixel_per_w = 0.0; // eye-space width of one pixel per unit of clip w

    Projector(const Camera& camera, const Vec3d& origin);
};

/// A point as Projector sees it.
struct Projected
{
    Vec2d window;
    double depth = 0.0;    // eye-space distance along the view direction
    double w = 0.0;        // clip w
    bool front = false;    // clip w > 0: the point has a window position
    bool in_depth = false; // within the near and far planes, so a renderer would draw it
};

inline Projected project(const Projector& pr, const Vec3f& position)
{
    const Vec4d p(position.x(), position.y(), position.z(), 1.0);
    const Vec4d h = pr.window_h * p;
    Projected out;
    out.front = h.w() > 0.0;
    if (!out.front)
        return out;
    out.window = Vec2d(h.x() / h.w(), h.y() / h.w());
    out.in_depth = h.z() >= -h.w() && h.z() <= h.w();
    out.depth = pr.eye_depth.dot(p);
    out.w = h.w();
    return out;
}

/// The depth buffer of points drawn as point_size squares (SPEC §2, thesis 5.2.3), one float
/// per viewport pixel, filled on the CPU (no OpenGL context): selection through the view, and
/// picking in the viewer, give the same answer headless as on screen.
class DepthBuffer
{
public:
    DepthBuffer(const Camera& camera, int point_size)
        : x0_(camera.viewport[0])
        , y0_(camera.viewport[1])
        , width_(camera.viewport[2])
        , height_(camera.viewport[3])
        , size_(point_size)
        , keys_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_),
                detail::kEmptyKey)
    {
    }

    // The pixel holding a window position, or -1 outside the viewport.
    std::int64_t pixel(const Vec2d& w) const
    {
        const double fx = std::floor(w.x() - x0_);
        const double fy = std::floor(w.y() - y0_);
        if (!(fx >= 0.0 && fx < width_ && fy >= 0.0 && fy < height_))
            return -1;
        return static_cast<std::int64_t>(fy) * width_ + static_cast<std::int64_t>(fx);
    }

    // As OpenGL rasterizes a point of size s: the s x s pixels whose centres lie in the square
    // of side s around the window position. Concurrent calls are safe (atomic minimum).
    void splat(const Vec2d& w, float depth)
    {
        const double half = 0.5 * size_;
        const double fx = std::floor(w.x() - x0_ - half + 0.5);
        const double fy = std::floor(w.y() - y0_ - half + 0.5);
        // Clamp in double before the int conversion: off-screen positions can be huge.
        const auto lo_x = static_cast<int>(std::clamp(fx, 0.0, double(width_)));
        const auto hi_x = static_cast<int>(std::clamp(fx + size_, 0.0, double(width_)));
        const auto lo_y = static_cast<int>(std::clamp(fy, 0.0, double(height_)));
        const auto hi_y = static_cast<int>(std::clamp(fy + size_, 0.0, double(height_)));
        const std::uint32_t key = detail::depth_key(depth);
        for (int y = lo_y; y < hi_y; ++y)
            for (int x = lo_x; x < hi_x; ++x)
                detail::atomic_min(keys_[static_cast<std::size_t>(y) * width_ + x], key);
    }

    float depth(std::int64_t pixel) const
    {
        return detail::key_depth(keys_[static_cast<std::size_t>(pixel)]);
    }

private:
    int x0_;
    int y0_;
    int width_;
    int height_;
    int size_;
    std::vector<std::uint32_t> keys_;
};

/// Pixels [x0, x0 + width) x [y0, y0 + height) of a viewport, counted from its bottom-left
/// corner; they may reach beyond the viewport, where points drawn off screen still shape the
/// surface next to its edge.
struct PixelRect
{
    int x0 = 0;
    int y0 = 0;
    int width = 0;
    int height = 0;
};

/// \brief The depth test of "visible only" against the surface the points draw (SPEC §2, thesis
/// 5.2.3): a point is visible unless the square of another point (point_size pixels, as OpenGL
/// draws it) covers its pixel and lies in front of it by more than that square's own surface
/// explains.
/// \details A square stands for the patch of surface around its point. Where the view meets the
/// surface at a grazing angle the patch is steep, and the depth of the points around changes
/// across it by their distance times the slope: a buffer of one depth per pixel calls them
/// hidden (every front point within 17 degrees of a sphere's silhouette, say). So add() keeps
/// the nearest point of each pixel with its exact window position, finish() estimates for each
/// the depth slope of the surface it lies on (eye depth per pixel) from the points around it,
/// and visible() hides a point only behind a square nearer by more than
/// base + kSlopeFactor x slope x (screen distance of the two points), or by more than base
/// with follow_slope off. Pure CPU, no OpenGL context; the same result for any thread count.
class VisibilityBuffer
{
public:
    struct Tolerance
    {
        double base = 0.0;        ///< eye-space depth a point may always lie behind a square, >= 0
        bool follow_slope = true; ///< plus the squares' own slope; false: base alone
    };

    /// The buffer over `rect` (pixels of camera's viewport) for points drawn as point_size
    /// squares, 1..64.
    VisibilityBuffer(const Camera& camera, int point_size, const PixelRect& rect,
                     const Tolerance& tolerance);

    /// Offers a point at window position `window` with eye depth `depth`; each pixel keeps its
    /// nearest (ties to the smaller position within the pixel, so the order of the calls does not
    /// matter). Points outside the rectangle are ignored. Concurrent calls are safe.
    void add(const Vec2d& window, float depth)
    {
        const double tx = window.x() - origin_x_;
        const double ty = window.y() - origin_y_;
        const double fx = std::floor(tx);
        const double fy = std::floor(ty);
        if (!(fx >= 0.0 && fx < rect_.width && fy >= 0.0 && fy < rect_.height))
            return;
        const std::uint64_t key = std::uint64_t{detail::depth_key(depth)} << 32 |
                                  fraction(tx - fx) << 16 | fraction(ty - fy);
        detail::atomic_min(
            keys_[static_cast<std::size_t>(fy) * rect_.width + static_cast<std::size_t>(fx)], key);
    }

    /// Once every point was added: the surfaces' slopes, and per pixel the depth bounds that
    /// decide most points at once.
    void finish();

    /// After finish(): whether a point at window position `window` and eye depth `depth` is
    /// visible; false outside the rectangle. \pre The point was added.
    bool visible(const Vec2d& window, float depth) const
    {
        const double fx = std::floor(window.x() - origin_x_);
        const double fy = std::floor(window.y() - origin_y_);
        if (!(fx >= 0.0 && fx < rect_.width && fy >= 0.0 && fy < rect_.height))
            return false;
        const auto px = static_cast<int>(fx);
        const auto py = static_cast<int>(fy);
        const float* bounds = &bounds_[2 * (static_cast<std::size_t>(py) * rect_.width + px)];
        if (depth <= bounds[0])
            return true;
        if (depth > bounds[1])
            return false;
        return visible_near(window, depth, px, py);
    }

private:
    // A position within a pixel, [0, 1), in 1/65536 pixel.
    static std::uint64_t fraction(double f)
    {
        return std::min(static_cast<std::uint64_t>(f * 65536.0), std::uint64_t{65535});
    }
    std::pair<int, int> columns(int y0, int y1, int reach) const;
    void find_spans(int y0, int y1);
    void find_slopes(int y0, int y1);
    void find_bounds(int y0, int y1);
    template <class F>
    bool any_cover(int px, int py, F&& f) const;
    // visible() for a point between its pixel's bounds: the test against each square.
    bool visible_near(const Vec2d& window, float depth, int px, int py) const;

    double origin_x_; // window position of the rectangle's bottom-left corner
    double origin_y_;
    double w_per_depth_; // clip w = w_per_depth_ * eye depth + w_at_eye_ (gluPerspective, glOrtho)
    double w_at_eye_;
    double pixel_per_w_;
    PixelRect rect_;
    int size_;
    Tolerance tolerance_;
    // Per pixel, depth_key << 32 | its nearest point's position within the pixel, x << 16 | y;
    // all ones when empty.
    std::vector<std::uint64_t> keys_;
    // Per row, the first and last pixel holding a point (first > last: none). Per pixel of those
    // spans, the slope of its point's surface (eye depth per pixel), and two depths: below the
    // first a point there is visible, above the second hidden.
    std::vector<std::pair<int, int>> spans_;
    std::unique_ptr<float[]> slopes_;
    std::unique_ptr<float[]> bounds_;
};

} // namespace colorsurf
