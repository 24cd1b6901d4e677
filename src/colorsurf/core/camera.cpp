// SPDX-License-Identifier: MIT
#include "colorsurf/core/camera.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/line_breaks.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace colorsurf
{

Vec3d Camera::project(const Vec3d& world) const
{
    const Vec4d clip = projection * (view * Vec4d(world.x(), world.y(), world.z(), 1.0));
    if (!(clip.w() > 0.0))
        return {0.0, 0.0, std::numeric_limits<double>::infinity()};
    const Vec3d ndc = clip.head<3>() / clip.w();
    return {viewport[0] + viewport[2] * (ndc.x() + 1.0) / 2.0,
            viewport[1] + viewport[3] * (ndc.y() + 1.0) / 2.0, (ndc.z() + 1.0) / 2.0};
}

Vec3d Camera::unproject(const Vec3d& window) const
{
    const Vec4d ndc(2.0 * (window.x() - viewport[0]) / viewport[2] - 1.0,
                    2.0 * (window.y() - viewport[1]) / viewport[3] - 1.0, 2.0 * window.z() - 1.0,
                    1.0);
    const Vec4d world = (projection * view).inverse() * ndc;
    return world.head<3>() / world.w();
}

Mat4d look_at(const Vec3d& eye, const Vec3d& center, const Vec3d& up)
{
    const Vec3d f = (center - eye).normalized();
    const Vec3d s = f.cross(up).normalized();
    const Vec3d u = s.cross(f);
    Mat4d m = Mat4d::Identity();
    m.block<1, 3>(0, 0) = s.transpose();
    m.block<1, 3>(1, 0) = u.transpose();
    m.block<1, 3>(2, 0) = -f.transpose();
    m(0, 3) = -s.dot(eye);
    m(1, 3) = -u.dot(eye);
    m(2, 3) = f.dot(eye);
    return m;
}

Mat4d perspective(double fov_y_degrees, double aspect, double z_near, double z_far)
{
    if (!(fov_y_degrees > 0.0 && fov_y_degrees < 180.0) || !(aspect > 0.0) || !(z_near > 0.0) ||
        !(z_far > z_near))
        throw InvalidInput("perspective: need 0 < fov < 180, aspect > 0, 0 < near < far");
    const double f = 1.0 / std::tan(fov_y_degrees * std::numbers::pi / 360.0);
    Mat4d m = Mat4d::Zero();
    m(0, 0) = f / aspect;
    m(1, 1) = f;
    m(2, 2) = (z_far + z_near) / (z_near - z_far);
    m(2, 3) = 2.0 * z_far * z_near / (z_near - z_far);
    m(3, 2) = -1.0;
    return m;
}

Mat4d orthographic(double left, double right, double bottom, double top, double z_near,
                   double z_far)
{
    if (!(right > left) || !(top > bottom) || !(z_far > z_near))
        throw InvalidInput("orthographic: need left < right, bottom < top, near < far");
    Mat4d m = Mat4d::Identity();
    m(0, 0) = 2.0 / (right - left);
    m(1, 1) = 2.0 / (top - bottom);
    m(2, 2) = -2.0 / (z_far - z_near);
    m(0, 3) = -(right + left) / (right - left);
    m(1, 3) = -(top + bottom) / (top - bottom);
    m(2, 3) = -(z_far + z_near) / (z_far - z_near);
    return m;
}

ViewAxes view_axes(ViewPreset preset)
{
    switch (preset)
    {
    case ViewPreset::Top:
        return {Vec3d(0, 0, -1), Vec3d(0, 1, 0)};
    case ViewPreset::Iso:
        return {Vec3d(1, 1, -1), Vec3d(0, 0, 1)};
    case ViewPreset::Front:
        break;
    }
    return {Vec3d(0, 1, 0), Vec3d(0, 0, 1)}; // the eye at -y looking along +y
}

ViewPreset view_preset_from_string(std::string_view name)
{
    if (name == "front")
        return ViewPreset::Front;
    if (name == "top")
        return ViewPreset::Top;
    if (name == "iso")
        return ViewPreset::Iso;
    throw InvalidInput("unknown view '" + std::string(name) + "': expected front, top or iso");
}

double fit_distance(const BBox& box, const Vec3d& direction, const Vec3d& up, double fov_y_degrees,
                    double aspect)
{
    const double tan_y = std::tan(fov_y_degrees * std::numbers::pi / 360.0);
    const double tan_x = tan_y * aspect;
    const double h = std::max(box.empty() ? 0.0 : box.diagonal(), 1e-9);
    if (box.empty())
        return (h / 2.0) / tan_y;
    const Vec3d forward = direction.normalized();
    const Vec3d right = forward.cross(up).normalized();
    const Vec3d screen_up = right.cross(forward);
    const Vec3d c = box.center();
    double d = 0.0;
    for (int k = 0; k < 8; ++k)
    {
        const Vec3d corner(k & 1 ? box.max.x() : box.min.x(), k & 2 ? box.max.y() : box.min.y(),
                           k & 4 ? box.max.z() : box.min.z());
        const Vec3d r = corner - c;
        const double toward_eye = -r.dot(forward);
        d = std::max({d, toward_eye + std::abs(r.dot(screen_up)) / tan_y,
                      toward_eye + std::abs(r.dot(right)) / tan_x});
    }
    return std::max(1.02 * d, 1e-9);
}

Camera fit_camera(const BBox& box, int width, int height, double fov_y_degrees,
                  const Vec3d& direction, const Vec3d& up)
{
    if (width <= 0 || height <= 0)
        throw InvalidInput("fit_camera: viewport must be at least 1x1 pixels");
    const Vec3d center = box.empty() ? Vec3d::Zero() : box.center();
    const double h = std::max(box.diagonal(), 1e-9);
    const double d = fit_distance(box, direction, up, fov_y_degrees, double(width) / height);
    const Vec3d eye = center - direction.normalized() * d;
    Camera cam;
    cam.view = look_at(eye, center, up);
    cam.projection =
        perspective(fov_y_degrees, double(width) / height, std::max(d - h, d * 1e-3), d + h);
    cam.viewport = {0, 0, width, height};
    return cam;
}

namespace
{

// The tangent-plane extent of the points seen from `eye` along the frame (right, up, forward):
// x / depth and y / depth, and the depth range. Throws when a point is behind the eye or too
// far off the axis.
struct AngularExtent
{
    double x0 = 0, x1 = 0, y0 = 0, y1 = 0, near = 0, far = 0;
};

AngularExtent angular_extent(const ScanCloud& cloud, const Vec3d& eye, const Vec3d& right,
                             const Vec3d& up, const Vec3d& forward)
{
    const double max_tan = std::tan(kMaxSensorHalfAngleDeg * std::numbers::pi / 180.0);
    AngularExtent e{
        std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
        std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
        std::numeric_limits<double>::infinity(), 0.0};
    const Vec3d local_eye = eye - cloud.origin;
    for (const Vec3f& p : cloud.positions)
    {
        const Vec3d r = p.cast<double>() - local_eye;
        const double depth = r.dot(forward);
        const double x = r.dot(right);
        const double y = r.dot(up);
        if (!(depth > 0.0) || std::abs(x) > max_tan * depth || std::abs(y) > max_tan * depth)
            throw InvalidInput("the view from the scanner: the cloud surrounds its scanner (a "
                               "point lies more than " +
                               readable_number(kMaxSensorHalfAngleDeg) +
                               " degrees off the mean direction from it), so no single view "
                               "from it sees every point; use another view (front, top, iso)");
        e.x0 = std::min(e.x0, x / depth);
        e.x1 = std::max(e.x1, x / depth);
        e.y0 = std::min(e.y0, y / depth);
        e.y1 = std::max(e.y1, y / depth);
        e.near = std::min(e.near, depth);
        e.far = std::max(e.far, depth);
    }
    return e;
}

} // namespace

SensorView sensor_camera(const ScanCloud& cloud, int width, int height)
{
    if (width <= 0 || height <= 0)
        throw InvalidInput("sensor_camera: viewport must be at least 1x1 pixels");
    const std::optional<Vec3d> scanner = scanner_position(cloud);
    if (!scanner || cloud.empty())
        throw InvalidInput(
            "the view from the scanner needs a cloud in its scanner's frame (the world origin, "
            "where the scanner stands, outside the cloud's bounding box, and no scan mode set), "
            "and this cloud is not one: use another view (front, top, iso)");
    SensorView v;
    v.eye = cloud.origin + *scanner; // world
    Vec3d sum = Vec3d::Zero();
    for (const Vec3f& p : cloud.positions)
    {
        const Vec3d r = p.cast<double>() - *scanner;
        const double n = r.norm();
        if (n > 0.0)
            sum += r / n;
    }
    if (!(sum.norm() > 0.0))
        throw InvalidInput("the view from the scanner: the points have no mean direction from "
                           "it (they surround it); use another view (front, top, iso)");
    v.direction = sum.normalized();
    const Vec3d& d = v.direction;
    const bool optical = std::abs(d.z()) > std::max(std::abs(d.x()), std::abs(d.y()));
    auto frame = [&](const Vec3d& axis, Vec3d& right, Vec3d& up)
    {
        up = optical ? Vec3d(0, -1, 0) : Vec3d(0, 0, 1);
        up = (up - up.dot(axis) * axis).normalized();
        right = axis.cross(up);
    };
    Vec3d right, up;
    frame(v.direction, right, up);
    // Aim at the middle of the points' extent, then fit the field of view about it.
    const AngularExtent first = angular_extent(cloud, v.eye, right, up, v.direction);
    v.direction =
        (v.direction + 0.5 * (first.x0 + first.x1) * right + 0.5 * (first.y0 + first.y1) * up)
            .normalized();
    frame(v.direction, right, up);
    const AngularExtent e = angular_extent(cloud, v.eye, right, up, v.direction);
    v.up = up;
    const double aspect = double(width) / height;
    const double half_x = std::max(std::abs(e.x0), std::abs(e.x1));
    const double half_y = std::max(std::abs(e.y0), std::abs(e.y1));
    const double tan_half = 1.04 * std::max({half_y, half_x / aspect, 1e-9});
    v.fov_y_degrees = std::min(2.0 * std::atan(tan_half) * 180.0 / std::numbers::pi, 179.0);
    v.camera.view = look_at(v.eye, v.eye + v.direction, v.up);
    const double z_near = std::max(0.5 * e.near, 1e-6 * e.far);
    v.camera.projection = perspective(v.fov_y_degrees, aspect, z_near, 2.0 * e.far);
    v.camera.viewport = {0, 0, width, height};
    return v;
}

std::optional<SensorView> scanner_view(const ScanCloud& cloud, int width, int height)
{
    if (width <= 0 || height <= 0 || !scanner_position(cloud))
        return std::nullopt;
    try
    {
        return sensor_camera(cloud, width, height);
    }
    catch (const InvalidInput&)
    {
        return std::nullopt; // a cloud that surrounds its scanner (a panorama): no one view
    }
}

} // namespace colorsurf
