// SPDX-License-Identifier: MIT
#include "colorsurf/render/orbit.h"

#include "colorsurf/core/error.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace colorsurf::render
{

namespace
{

double half_angle_tan(double fov_y_degrees)
{
    return std::tan(fov_y_degrees * std::numbers::pi / 360.0);
}

// The nearest rotation to m (drift of many small turns removed).
Eigen::Matrix3d orthonormalized(const Eigen::Matrix3d& m)
{
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
    if (r.determinant() < 0.0)
    {
        Eigen::Matrix3d u = svd.matrixU();
        u.col(2) = -u.col(2);
        r = u * svd.matrixV().transpose();
    }
    return r;
}

// A mouse pixel on the arcball's unit sphere: the ball fills the smaller side of the viewport.
Vec3d on_ball(const Vec2d& mouse, int width, int height)
{
    const double r = 0.5 * std::min(width, height);
    const Vec2d p((mouse.x() - 0.5 * width) / r, (0.5 * height - mouse.y()) / r);
    const double d2 = p.squaredNorm();
    if (d2 <= 1.0)
        return Vec3d(p.x(), p.y(), std::sqrt(1.0 - d2));
    return Vec3d(p.x(), p.y(), 0.0) / std::sqrt(d2);
}

} // namespace

Camera OrbitCamera::camera(int width, int height) const
{
    if (width <= 0 || height <= 0)
        throw InvalidInput("a camera needs a viewport of at least 1x1 pixels");
    Camera cam;
    const Vec3d e = eye();
    cam.view = Mat4d::Identity();
    cam.view.block<3, 3>(0, 0) = rotation;
    cam.view.block<3, 1>(0, 3) = -rotation * e;
    const double h = std::max(scene_size, 1e-9);
    const double aspect = double(width) / height;
    if (orthographic)
    {
        const double half_h = distance * half_angle_tan(fov_y_degrees);
        cam.projection = colorsurf::orthographic(-half_h * aspect, half_h * aspect, -half_h, half_h,
                                                 distance - h, distance + h);
    }
    else
        cam.projection = perspective(fov_y_degrees, aspect, std::max(distance - h, distance * 1e-3),
                                     distance + h);
    cam.viewport = {0, 0, width, height};
    return cam;
}

OrbitCamera fit_orbit(const BBox& box, const Vec3d& direction, const Vec3d& up, double aspect,
                      double fov_y_degrees)
{
    OrbitCamera o;
    o.center = box.empty() ? Vec3d::Zero() : box.center();
    o.scene_size = std::max(box.empty() ? 1.0 : box.diagonal(), 1e-9);
    o.fov_y_degrees = fov_y_degrees;
    o.distance = fit_distance(box, direction, up, fov_y_degrees, aspect);
    const Mat4d view = look_at(o.center - direction.normalized() * o.distance, o.center, up);
    o.rotation = view.block<3, 3>(0, 0);
    return o;
}

OrbitCamera orbit_from_camera(const Camera& camera, const BBox& box)
{
    OrbitCamera o;
    o.rotation = orthonormalized(camera.view.block<3, 3>(0, 0));
    const Vec3d eye = -o.rotation.transpose() * camera.view.block<3, 1>(0, 3);
    const Vec3d forward = -o.rotation.row(2).transpose();
    o.scene_size = std::max(box.empty() ? 1.0 : box.diagonal(), 1e-9);
    const Vec3d target = box.empty() ? eye + forward : box.center();
    const double depth = std::max((target - eye).dot(forward), 1e-3 * o.scene_size);
    const Mat4d& p = camera.projection;
    o.orthographic = p(3, 3) != 0.0;
    if (!o.orthographic && p(1, 1) > 0.0)
        o.fov_y_degrees = 360.0 / std::numbers::pi * std::atan(1.0 / p(1, 1));
    if (o.orthographic && p(1, 1) > 0.0)
    {
        // Same picture: the eye slides along its axis to the distance that gives the box's
        // half height at the field of view.
        o.distance = (1.0 / p(1, 1)) / half_angle_tan(o.fov_y_degrees);
        o.center = eye + forward * depth;
        return o;
    }
    o.distance = depth;
    o.center = eye + forward * depth;
    return o;
}

void arcball(OrbitCamera& orbit, const Vec2d& from, const Vec2d& to, int width, int height)
{
    if (width <= 0 || height <= 0)
        return;
    const Vec3d a = on_ball(from, width, height);
    const Vec3d b = on_ball(to, width, height);
    // The scene turns with the mouse: in camera axes, the turn taking a to b.
    const Eigen::Matrix3d turn = Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
    orbit.rotation = orthonormalized(turn * orbit.rotation);
}

void pan(OrbitCamera& orbit, const Vec2d& delta, int height)
{
    if (height <= 0)
        return;
    const double per_pixel = 2.0 * orbit.distance * half_angle_tan(orbit.fov_y_degrees) / height;
    const Vec3d right = orbit.rotation.row(0).transpose();
    const Vec3d up = orbit.rotation.row(1).transpose();
    orbit.center += (-delta.x() * right + delta.y() * up) * per_pixel;
}

void zoom(OrbitCamera& orbit, double factor)
{
    if (!(factor > 0.0) || !std::isfinite(factor))
        return;
    orbit.distance =
        std::clamp(orbit.distance / factor, 1e-6 * orbit.scene_size, 1e3 * orbit.scene_size);
}

} // namespace colorsurf::render
