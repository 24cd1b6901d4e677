// SPDX-License-Identifier: MIT
// An OpenGL 3.3 core context with no window and no X server: EGL on Mesa's surfaceless
// platform (llvmpipe without a GPU), for pictures in reports, tests and `colorsurf render`.
#pragma once

#include <memory>
#include <string>

namespace colorsurf::render
{

/// A headless OpenGL 3.3 core context, current on the thread that made it. It has no default
/// framebuffer: draw into a Framebuffer. One per thread at a time.
class OffscreenContext
{
public:
    /// \throws Error naming what failed (no EGL display, no OpenGL 3.3 core) and what to
    /// install (libegl-mesa0, libgl1-mesa-dri).
    OffscreenContext();
    ~OffscreenContext();
    OffscreenContext(const OffscreenContext&) = delete;
    OffscreenContext& operator=(const OffscreenContext&) = delete;

    /// Makes the context current on the calling thread again.
    void make_current();
    /// "4.5 (Core Profile) Mesa 22.3.6, llvmpipe (LLVM 15.0.6, 256 bits)".
    std::string description() const;

private:
    struct Egl;
    std::unique_ptr<Egl> egl_;
};

/// The GL version and renderer strings of the current context.
std::string describe_current_context();

/// The multisampling a picture gets when the caller does not say: 4 on a GPU, none on a
/// software rasterizer (Mesa's llvmpipe, softpipe), where 4 samples cost three times the
/// frame (2M faces at 1024x768: 0.50 s against 0.17 s) for smoother edges only.
int default_samples();

} // namespace colorsurf::render
