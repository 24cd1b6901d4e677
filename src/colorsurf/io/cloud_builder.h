// SPDX-License-Identifier: MIT
// Shared pieces of the point readers: the global shift of large coordinates and color scaling.
#pragma once

#include "colorsurf/core/scan_cloud.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace colorsurf::io
{

/// Coordinates above this magnitude make a reader shift the cloud: float32 has ~0.06 mm steps
/// at 1 km, but only ~6 cm at 1000 km (survey coordinates).
inline constexpr double kShiftThreshold = 1.0e4;

/// True when float holds the coordinate `v` as a number: finite, at most FLT_MAX (~3.4e38) in
/// magnitude and, unless 0, not so small that it would round to 0 (below half of float's
/// smallest magnitude, ~1.4e-45). Overflow to infinity and underflow to 0 lose the value alike,
/// and both are refused (docs/FORMATS.md, "What a file must be").
inline bool float_holds(double v)
{
    if (!(std::fabs(v) <= double(std::numeric_limits<float>::max())))
        return false;
    return v == 0.0 || static_cast<float>(v) != 0.0f;
}

/// Converts world coordinates (double) to the cloud's local float frame. The first point with a
/// coordinate beyond kShiftThreshold fixes ScanCloud::origin (rounded to whole units), unless
/// shifting is disabled or an origin was already set.
class LocalFrame
{
public:
    LocalFrame(ScanCloud& cloud, bool shift)
        : cloud_(cloud)
        , decided_(!shift || !cloud.origin.isZero())
    {
    }

    /// True when (x, y, z) is finite and has a local float position: every coordinate less the
    /// origin's is one float holds (float_holds: not beyond FLT_MAX, and not a nonzero value
    /// that would round to 0). Decides nothing, so that a point the reader rejects does not fix
    /// the origin. Readers test this before operator().
    bool fits(double x, double y, double z) const
    {
        if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z)))
            return false;
        const Vec3d o = decided_ ? cloud_.origin : origin_for(x, y, z);
        return float_holds(x - o.x()) && float_holds(y - o.y()) && float_holds(z - o.z());
    }

    /// The local float position of a point that fits().
    Vec3f operator()(double x, double y, double z)
    {
        if (!decided_)
        {
            decided_ = true;
            cloud_.origin = origin_for(x, y, z);
        }
        const Vec3d& o = cloud_.origin;
        return {static_cast<float>(x - o.x()), static_cast<float>(y - o.y()),
                static_cast<float>(z - o.z())};
    }

private:
    // The shift is for precision, not range: a first point beyond float's range fixes no
    // origin (it would make itself fit and blame the next point).
    static Vec3d origin_for(double x, double y, double z)
    {
        constexpr double kMax = std::numeric_limits<float>::max();
        if (!(std::fabs(x) <= kMax && std::fabs(y) <= kMax && std::fabs(z) <= kMax))
            return Vec3d::Zero();
        if (std::fabs(x) > kShiftThreshold || std::fabs(y) > kShiftThreshold ||
            std::fabs(z) > kShiftThreshold)
            return {std::round(x), std::round(y), std::round(z)};
        return Vec3d::Zero();
    }

    ScanCloud& cloud_;
    bool decided_;
};

/// Collects colors as read (any scale) and converts them once per file (SPEC §1): a file whose
/// color values all lie within 0..1 and are not all integers is 0..1, otherwise 0..255.
class ColorCollector
{
public:
    void reserve(std::size_t n) { raw_.reserve(3 * n); }
    /// False when a value is outside 0..255 or not finite (the caller reports the line).
    bool add(double r, double g, double b)
    {
        if (!(r >= 0 && r <= 255 && g >= 0 && g <= 255 && b >= 0 && b <= 255))
            return false;
        for (double v : {r, g, b})
        {
            if (v > 1.0)
                all_unit_ = false;
            if (v != std::floor(v))
                any_fraction_ = true;
        }
        raw_.insert(raw_.end(),
                    {static_cast<float>(r), static_cast<float>(g), static_cast<float>(b)});
        return true;
    }
    void pop() { raw_.resize(raw_.size() - 3); }
    bool unit_scale() const { return all_unit_ && any_fraction_; }
    /// Appends the converted colors to `out`.
    void finish(std::vector<Rgb8>& out) const
    {
        const float scale = unit_scale() ? 255.0f : 1.0f;
        out.reserve(out.size() + raw_.size() / 3);
        for (std::size_t i = 0; i < raw_.size(); i += 3)
            out.push_back({to_byte(raw_[i] * scale), to_byte(raw_[i + 1] * scale),
                           to_byte(raw_[i + 2] * scale)});
    }

private:
    static std::uint8_t to_byte(float v)
    {
        return static_cast<std::uint8_t>(std::lround(std::fmin(std::fmax(v, 0.0f), 255.0f)));
    }
    std::vector<float> raw_;
    bool all_unit_ = true;
    bool any_fraction_ = false;
};

} // namespace colorsurf::io
