// SPDX-License-Identifier: MIT
#include "colorsurf/core/camera.h"

#include "colorsurf/core/error.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <numbers>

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

Camera fit_camera(const BBox& box, int width, int height, double fov_y_degrees,
                  const Vec3d& direction, const Vec3d& up)
{
    if (width <= 0 || height <= 0)
        throw InvalidInput("fit_camera: viewport must be at least 1x1 pixels");
    const Vec3d center = box.empty() ? Vec3d::Zero() : box.center();
    const double h = std::max(box.diagonal(), 1e-9);
    const double d = (h / 2.0) / std::tan(fov_y_degrees * std::numbers::pi / 360.0);
    const Vec3d eye = center - direction.normalized() * d;
    Camera cam;
    cam.view = look_at(eye, center, up);
    cam.projection =
        perspective(fov_y_degrees, double(width) / height, std::max(d - h, d * 1e-3), d + h);
    cam.viewport = {0, 0, width, height};
    return cam;
}

} // namespace colorsurf
