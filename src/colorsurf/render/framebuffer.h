// SPDX-License-Identifier: MIT
// A framebuffer to draw into without a window, read back as a picture and as depth.
#pragma once

#include "colorsurf/core/image.h"
#include "colorsurf/render/gl.h"

#include <vector>

namespace colorsurf::render
{

/// An RGBA8 + 24-bit depth render target of a fixed size, multisampled when asked (resolved on
/// read). Needs a current OpenGL 3.3 context; its objects belong to that context.
class Framebuffer
{
public:
    /// \throws InvalidInput for a size outside 1..16384 or more samples than the context has;
    /// Error when the driver refuses the target.
    Framebuffer(int width, int height, int samples = 0);
    ~Framebuffer();
    Framebuffer(const Framebuffer&) = delete;
    Framebuffer& operator=(const Framebuffer&) = delete;

    int width() const { return width_; }
    int height() const { return height_; }
    /// Draws go here from now on.
    void bind() const;
    /// The picture drawn, top row first.
    Image read_color();
    /// The depth buffer drawn, window depth 0 (near) .. 1 (far, nothing drawn), row 0 at the
    /// bottom as OpenGL has it (window y).
    std::vector<float> read_depth();

private:
    void resolve();
    void release();

    int width_ = 0;
    int height_ = 0;
    int samples_ = 0;
    GLuint draw_fbo_ = 0;
    GLuint draw_buffers_[2] = {0, 0};
    GLuint read_fbo_ = 0; // the resolved copy, when multisampled
    GLuint read_buffers_[2] = {0, 0};
};

/// The color of the current read framebuffer as a picture (top row first); x, y, width,
/// height in window pixels.
Image read_pixels(int x, int y, int width, int height);
/// The window depth (0..1) of one pixel of the current read framebuffer, window coordinates.
float read_depth_at(int x, int y);

} // namespace colorsurf::render
