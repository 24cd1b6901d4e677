// SPDX-License-Identifier: MIT
#include "colorsurf/render/framebuffer.h"

#include "colorsurf/core/error.h"

#include <algorithm>
#include <cstring>
#include <string>

namespace colorsurf::render
{

namespace
{

GLuint make_target(GLuint* buffers, int width, int height, int samples)
{
    GLuint fbo = 0;
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(2, buffers);
    const GLenum formats[2] = {GL_RGBA8, GL_DEPTH_COMPONENT24};
    const GLenum attachments[2] = {GL_COLOR_ATTACHMENT0, GL_DEPTH_ATTACHMENT};
    for (int k = 0; k < 2; ++k)
    {
        glBindRenderbuffer(GL_RENDERBUFFER, buffers[k]);
        if (samples > 0)
            glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, formats[k], width, height);
        else
            glRenderbufferStorage(GL_RENDERBUFFER, formats[k], width, height);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachments[k], GL_RENDERBUFFER, buffers[k]);
    }
    return fbo;
}

} // namespace

Framebuffer::Framebuffer(int width, int height, int samples)
    : width_(width)
    , height_(height)
{
    if (width < 1 || height < 1 || width > 16384 || height > 16384)
        throw InvalidInput("a picture of " + std::to_string(width) + "x" + std::to_string(height) +
                           " pixels: each side must be 1..16384");
    GLint max_samples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    samples_ = std::clamp(samples, 0, static_cast<int>(max_samples));
    draw_fbo_ = make_target(draw_buffers_, width, height, samples_);
    bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    if (samples_ > 0)
    {
        read_fbo_ = make_target(read_buffers_, width, height, 0);
        complete = complete && glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    }
    if (!complete)
    {
        release();
        throw Error("offscreen rendering: the driver refuses a " + std::to_string(width) + "x" +
                    std::to_string(height) + " framebuffer");
    }
    bind();
}

Framebuffer::~Framebuffer()
{
    release();
}

void Framebuffer::release()
{
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteRenderbuffers(2, draw_buffers_);
    glDeleteFramebuffers(1, &draw_fbo_);
    if (read_fbo_)
    {
        glDeleteRenderbuffers(2, read_buffers_);
        glDeleteFramebuffers(1, &read_fbo_);
    }
    draw_fbo_ = read_fbo_ = 0;
}

void Framebuffer::bind() const
{
    glBindFramebuffer(GL_FRAMEBUFFER, draw_fbo_);
}

void Framebuffer::resolve()
{
    glBindFramebuffer(GL_READ_FRAMEBUFFER, draw_fbo_);
    if (!read_fbo_)
        return;
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, read_fbo_);
    glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_,
                      GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, read_fbo_);
}

Image Framebuffer::read_color()
{
    resolve();
    Image image = read_pixels(0, 0, width_, height_);
    bind();
    return image;
}

std::vector<float> Framebuffer::read_depth()
{
    resolve();
    std::vector<float> depth(static_cast<std::size_t>(width_) * height_);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width_, height_, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
    bind();
    return depth;
}

Image read_pixels(int x, int y, int width, int height)
{
    Image image(width, height);
    std::vector<std::uint8_t> rows(image.rgb.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(x, y, width, height, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
    // OpenGL's rows go bottom to top.
    const std::size_t stride = static_cast<std::size_t>(width) * 3;
    for (int r = 0; r < height; ++r)
        std::memcpy(image.rgb.data() + static_cast<std::size_t>(r) * stride,
                    rows.data() + static_cast<std::size_t>(height - 1 - r) * stride, stride);
    return image;
}

float read_depth_at(int x, int y)
{
    float depth = 1.0f;
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(x, y, 1, 1, GL_DEPTH_COMPONENT, GL_FLOAT, &depth);
    return depth;
}

} // namespace colorsurf::render
