// SPDX-License-Identifier: MIT
// Pictures without a window (`colorsurf render`, report pictures, tests): the viewer's renderer
// in an EGL context, drawn into a framebuffer and read back.
#pragma once

#include "colorsurf/core/camera.h"
#include "colorsurf/core/image.h"
#include "colorsurf/render/context.h"
#include "colorsurf/render/renderer.h"
#include "colorsurf/render/scene.h"

#include <memory>
#include <string>
#include <vector>

namespace colorsurf::render
{

/// The settings a scene is shown with by default: a mesh as lit faces, points as splats.
DrawSettings default_settings(const SceneData& data);

/// One picture and the depth it was drawn with.
struct Picture
{
    Image image;
    std::vector<float> depth; ///< window depth per pixel, row 0 at the bottom (1 = nothing)
    int samples = 0;          ///< the multisampling it was drawn with
};

/// A headless renderer: one context and its shaders, for any number of pictures.
class OffscreenRenderer
{
public:
    /// \throws Error when the machine has no EGL with OpenGL 3.3 (see OffscreenContext).
    OffscreenRenderer();
    ~OffscreenRenderer();

    /// Draws `data` through `camera` (its viewport's size, at most 16384 per side) with
    /// `samples`-times multisampling (-1: default_samples()). The depth is read only when
    /// asked.
    Picture render(const SceneData& data, const Camera& camera, const DrawSettings& settings,
                   int samples = -1, bool with_depth = false);
    /// The GL version and renderer ("4.5 (Core Profile) Mesa ..., llvmpipe ...").
    std::string description() const;

private:
    OffscreenContext context_;
    std::unique_ptr<Renderer> renderer_;
};

} // namespace colorsurf::render
