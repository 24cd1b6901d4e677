// SPDX-License-Identifier: MIT
// Draws a Scene through a Camera (SPEC §11, thesis 5.2): true vertex colors under a white
// headlight with color material, round point splats, flat or smooth shading, a wireframe
// overlay, scan lines with their breaks, marked points, axes with ticks.
#pragma once

#include "colorsurf/core/camera.h"
#include "colorsurf/core/types.h"
#include "colorsurf/render/gl.h"
#include "colorsurf/render/scene.h"

#include <array>
#include <vector>

namespace colorsurf::render
{

enum class Shading
{
    Flat,   ///< one normal per face, from the face itself
    Smooth, ///< the points' normals, interpolated (flat where the scene has none)
};

/// What to draw and how: the display settings of thesis 6.1.1.
struct DrawSettings
{
    bool points = true; ///< the points as splats
    bool mesh = true;   ///< the faces, lit
    bool wireframe = false;
    bool lines = false; ///< the scan lines as polylines, their breaks marked
    bool axes = false;  ///< three axes from the box's low corner, with ticks
    Shading shading = Shading::Smooth;
    float point_size = 3.0f; ///< pixels
    bool round_points = true;
    /// The camera is moving: draw a spread-out sample of `moving_points` points instead of
    /// everything (a mesh too, when it has more faces than that), so turning stays fluid.
    bool moving = false;
    std::size_t moving_points = 1'000'000;
    Rgb8 background{255, 255, 255};
    Rgb8 default_color{200, 200, 200}; ///< a scene without colors
    Rgb8 wire_color{40, 40, 40};
    Rgb8 break_color{255, 140, 0};
    /// The colors of the mark bits (mark::selected, color_boundary, preview).
    std::array<Rgb8, 3> marks{Rgb8{230, 30, 30}, Rgb8{0, 170, 255}, Rgb8{200, 0, 200}};
};

/// Ticks along one axis: world positions and the value each shows.
struct AxisTick
{
    int axis = 0; ///< 0 x, 1 y, 2 z
    Vec3d position;
    double value = 0.0;
};

/// The axes' ticks for a box: round steps (1, 2 or 5 times a power of ten) about five to ten
/// per axis, from the box's low corner along each axis.
std::vector<AxisTick> axis_ticks(const BBox& box);

/// The shader programs; draws Scenes into the bound framebuffer. Needs a current OpenGL 3.3
/// core context.
class Renderer
{
public:
    /// \throws Error when a shader does not compile (a driver without GLSL 3.30).
    Renderer();
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// Clears camera.viewport to the background and draws the scene.
    void draw(const Scene& scene, const Camera& camera, const DrawSettings& settings);

private:
    void draw_axes(const Scene& scene, const Mat4d& view, const Mat4d& projection);

    GLuint lit_ = 0;   // faces
    GLuint unlit_ = 0; // points, lines, wireframe, axes
    GLuint axes_vao_ = 0;
    GLuint axes_buffers_[2] = {0, 0};
};

} // namespace colorsurf::render
