// SPDX-License-Identifier: MIT
// colorsurf core math and color types.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry> // cross products, used throughout
#include <cstdint>
#include <limits>

namespace colorsurf
{

using Vec2d = Eigen::Vector2d; ///< window, polygon and parameter-plane points
using Vec3f = Eigen::Vector3f; ///< storage type of positions and normals (12 bytes, packed)
using Vec3d = Eigen::Vector3d; ///< computation type; also the global shift of large coordinates
using Vec4d = Eigen::Vector4d;
using Mat4d = Eigen::Matrix4d; ///< column-major, as OpenGL takes it

/// An 8-bit RGB color, 0..255 per channel.
struct Rgb8
{
    std::uint8_t r = 0;
    std::uint8_t g = 0;
    std::uint8_t b = 0;
    friend bool operator==(const Rgb8&, const Rgb8&) = default;
};
static_assert(sizeof(Rgb8) == 3);
static_assert(sizeof(Vec3f) == 12);

/// Axis-aligned bounding box; empty() until a point is added.
struct BBox
{
    Vec3d min = Vec3d::Constant(std::numeric_limits<double>::infinity());
    Vec3d max = Vec3d::Constant(-std::numeric_limits<double>::infinity());

    bool empty() const { return !(min.x() <= max.x()); }
    void add(const Vec3d& p)
    {
        min = min.cwiseMin(p);
        max = max.cwiseMax(p);
    }
    Vec3d center() const { return 0.5 * (min + max); }
    Vec3d extent() const { return empty() ? Vec3d::Zero() : Vec3d(max - min); }
    double diagonal() const { return extent().norm(); }
};

} // namespace colorsurf
