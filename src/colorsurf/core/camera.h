// SPDX-License-Identifier: MIT
// Camera: the gluProject / gluUnProject math that selection through the view relies on (SPEC §2,
// §11).
#pragma once

#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/types.h"

#include <array>
#include <optional>
#include <string_view>

namespace colorsurf
{

/// A view as OpenGL sets it up: model-view and projection (column-major), viewport in pixels.
/// Window coordinates follow OpenGL: origin at the bottom-left of the viewport's window,
/// depth 0 (near) .. 1 (far). Mouse pixels (origin top-left) convert with mouse_to_window().
struct Camera
{
    Mat4d view = Mat4d::Identity();
    Mat4d projection = Mat4d::Identity();
    std::array<int, 4> viewport{0, 0, 1, 1}; ///< x, y, width, height

    /// World point to window (x, y, depth), the gluProject formula. A point at or behind the
    /// eye plane (clip w <= 0) has no window position: it returns depth +inf.
    Vec3d project(const Vec3d& world) const;
    /// Window (x, y, depth) back to world, the gluUnProject formula.
    Vec3d unproject(const Vec3d& window) const;
    /// Mouse pixel (origin top-left of the window) to OpenGL window x, y.
    Vec2d mouse_to_window(double px, double py) const
    {
        return {px, static_cast<double>(viewport[1] + viewport[3]) - py};
    }
};

/// Right-handed look-at matrix (gluLookAt).
Mat4d look_at(const Vec3d& eye, const Vec3d& center, const Vec3d& up);
/// Perspective projection (gluPerspective); fov_y in degrees.
Mat4d perspective(double fov_y_degrees, double aspect, double z_near, double z_far);

/// Orthographic projection (glOrtho).
Mat4d orthographic(double left, double right, double bottom, double top, double z_near,
                   double z_far);

/// The named views of `colorsurf camera --view`, `colorsurf render --view` and the viewer.
enum class ViewPreset
{
    Front, ///< from -y, z up: the translating scanner's view
    Top,   ///< from +z, y up
    Iso,   ///< from -x -y +z, z up
};

/// A view's direction (from the eye to the center) and screen up.
struct ViewAxes
{
    Vec3d direction;
    Vec3d up;
};
ViewAxes view_axes(ViewPreset preset);
/// "front", "top", "iso"; throws InvalidInput otherwise.
ViewPreset view_preset_from_string(std::string_view name);

/// The distance from the box center at which a camera looking along `direction` (screen up
/// `up`) with a vertical field of view fov_y and the aspect width / height sees the whole box:
/// d = (h/2)·cot(θ/2) (SPEC §11) taken for every corner, h/2 its offset across the view and
/// θ the field of view on that side, plus the corner's offset toward the eye (a corner nearer
/// the eye needs more room), with 2 % to spare.
double fit_distance(const BBox& box, const Vec3d& direction, const Vec3d& up, double fov_y_degrees,
                    double aspect);

/// A camera looking at the box center from fit_distance() (SPEC §11), along `direction` (from
/// the eye to the center), with a viewport of width × height pixels: every corner of the box
/// is in the picture.
Camera fit_camera(const BBox& box, int width, int height, double fov_y_degrees = 45.0,
                  const Vec3d& direction = Vec3d(0, 0, -1), const Vec3d& up = Vec3d(0, 1, 0));

/// The view from a cloud's scanner, and how it was set up.
struct SensorView
{
    Camera camera;
    Vec3d eye = Vec3d::Zero();        ///< world: the scanner
    Vec3d direction = Vec3d::UnitZ(); ///< world, unit: the view's axis
    Vec3d up = -Vec3d::UnitY();       ///< world, unit: the screen's up, across the direction
    double fov_y_degrees = 0.0;
};

/// Points further than this off the mean direction from the scanner cannot be in one view:
/// the cloud surrounds its scanner (a panorama).
inline constexpr double kMaxSensorHalfAngleDeg = 80.0;

/// \brief The view from the scanner of a cloud in its scanner's frame (scanner_position()): the
/// eye at the scanner, looking at the middle of the points' angular extent from it, the field
/// of view the least that holds every point (plus 4 % each side) at the viewport's aspect.
/// Screen up is -y when the view looks mostly along ±z (a camera's optical frame, as OpenCV,
/// ROS optical frames and colorsurf's depth frames have it: x right, y down, z forward, so
/// screen x, y follow the depth image's columns and rows), else +z (a z-up scanner looking
/// out, as terrestrial scans are stored).
/// \throws InvalidInput when the cloud has no scanner position (not in its scanner's frame),
/// or surrounds it (a point more than kMaxSensorHalfAngleDeg off the view's axis or behind the
/// eye), or the viewport is empty.
SensorView sensor_camera(const ScanCloud& cloud, int width, int height);

/// The view a scan is first shown in by the viewer and the report: its scanner's
/// (sensor_camera) when it is in its scanner's frame and no panorama; none otherwise (the
/// caller's fitted view), nor for an empty viewport.
std::optional<SensorView> scanner_view(const ScanCloud& cloud, int width, int height);

} // namespace colorsurf
