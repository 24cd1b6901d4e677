// SPDX-License-Identifier: MIT
// Camera projection of many points at once and a CPU depth buffer of them (SPEC §2, §11).
#pragma once

#include "colorsurf/core/camera.h"
#include "colorsurf/core/types.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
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

inline void atomic_min(std::uint32_t& slot, std::uint32_t key)
{
    std::atomic_ref<std::uint32_t> ref(slot);
    std::uint32_t current = ref.load(std::memory_order_relaxed);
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

} // namespace colorsurf
