// SPDX-License-Identifier: MIT
#include "colorsurf/core/depth_buffer.h"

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

} // namespace colorsurf
