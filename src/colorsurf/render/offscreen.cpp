// SPDX-License-Identifier: MIT
#include "colorsurf/render/offscreen.h"

#include "colorsurf/core/error.h"
#include "colorsurf/render/framebuffer.h"

namespace colorsurf::render
{

DrawSettings default_settings(const SceneData& data)
{
    DrawSettings s;
    s.mesh = !data.faces.empty();
    s.points = data.faces.empty();
    return s;
}

OffscreenRenderer::OffscreenRenderer()
    : renderer_(std::make_unique<Renderer>())
{
}

OffscreenRenderer::~OffscreenRenderer()
{
    try
    {
        context_.make_current();
        renderer_.reset();
    }
    catch (const Error&)
    {
        // The context cannot be made current: its objects go with it.
        (void)renderer_.release();
    }
}

Picture OffscreenRenderer::render(const SceneData& data, const Camera& camera,
                                  const DrawSettings& settings, int samples, bool with_depth)
{
    context_.make_current();
    const int width = camera.viewport[0] + camera.viewport[2];
    const int height = camera.viewport[1] + camera.viewport[3];
    const int used = samples < 0 ? default_samples() : samples;
    Framebuffer target(width, height, used);
    Scene scene;
    scene.set(data, {.lines = settings.lines, .moving = false});
    renderer_->draw(scene, camera, settings);
    Picture out;
    out.samples = used;
    out.image = target.read_color();
    if (with_depth)
        out.depth = target.read_depth();
    glFinish();
    return out;
}

std::string OffscreenRenderer::description() const
{
    return describe_current_context();
}

} // namespace colorsurf::render
