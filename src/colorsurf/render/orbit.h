// SPDX-License-Identifier: MIT
// The viewer's camera (SPEC §11, thesis 5.1-5.2): fitted to the scene, turned by an arcball,
// panned, zoomed, perspective or orthographic, giving the Camera (view, projection, viewport)
// that the renderer draws with, selection projects through, and `colorsurf camera` writes.
#pragma once

#include "colorsurf/core/camera.h"
#include "colorsurf/core/types.h"

#include <Eigen/Core>

namespace colorsurf::render
{

/// A camera orbiting a center: the eye at center + distance * back, looking at the center.
struct OrbitCamera
{
    Vec3d center = Vec3d::Zero();
    double distance = 1.0;
    /// World to camera axes: rows right, up, back (the eye looks along -back), orthonormal.
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    double fov_y_degrees = 45.0;
    bool orthographic = false;
    /// The scene's size (its box diagonal) for the near and far planes.
    double scene_size = 1.0;

    Vec3d eye() const { return center + rotation.row(2).transpose() * distance; }
    /// The camera for a viewport of width x height pixels. A perspective camera fitted by
    /// fit_orbit() is exactly fit_camera()'s.
    Camera camera(int width, int height) const;
};

/// The camera of fit_camera() (SPEC §11: the whole box in a picture of the aspect width /
/// height) as an orbit.
OrbitCamera fit_orbit(const BBox& box, const Vec3d& direction, const Vec3d& up, double aspect,
                      double fov_y_degrees = 45.0);
inline OrbitCamera fit_orbit(const BBox& box, ViewPreset preset, double aspect)
{
    const ViewAxes axes = view_axes(preset);
    return fit_orbit(box, axes.direction, axes.up, aspect);
}

/// The orbit that sees what `camera` sees, turning about the point on its axis at the depth
/// of the box center (the view and, for a perspective camera, the field of view kept).
OrbitCamera orbit_from_camera(const Camera& camera, const BBox& box);

/// Turns the scene as a virtual trackball (Shoemake's arcball, thesis 5.2.2) dragged from
/// mouse pixel `from` to `to` (origin top-left) in a width x height viewport: the point under
/// the mouse follows it; a drag outside the ball turns about the view axis.
void arcball(OrbitCamera& orbit, const Vec2d& from, const Vec2d& to, int width, int height);
/// Moves the scene with the mouse by `delta` pixels (at the depth of the center).
void pan(OrbitCamera& orbit, const Vec2d& delta, int height);
/// Moves the eye towards the center (factor > 1) or away (factor < 1); an orthographic view
/// shrinks or widens the same way.
void zoom(OrbitCamera& orbit, double factor);

} // namespace colorsurf::render
