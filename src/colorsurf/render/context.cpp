// SPDX-License-Identifier: MIT
#include "colorsurf/render/context.h"

#include "colorsurf/core/error.h"
#include "colorsurf/render/gl.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <cstdio>

namespace colorsurf::render
{

namespace
{

[[noreturn]] void fail(const char* what)
{
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", static_cast<unsigned>(eglGetError()));
    throw Error(std::string("offscreen rendering: ") + what + " (EGL error " + code +
                "); it needs EGL with OpenGL 3.3 core, on Debian the packages libegl-mesa0 and "
                "libgl1-mesa-dri (Mesa's llvmpipe renders without a GPU)");
}

} // namespace

struct OffscreenContext::Egl
{
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
};

OffscreenContext::OffscreenContext()
    : egl_(std::make_unique<Egl>())
{
    // Mesa's surfaceless platform needs neither an X server nor a GPU device; a machine whose
    // EGL lacks it (another vendor's) may still offer the default display.
    egl_->display =
        eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (egl_->display == EGL_NO_DISPLAY || !eglInitialize(egl_->display, &major, &minor))
    {
        egl_->display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
        if (egl_->display == EGL_NO_DISPLAY || !eglInitialize(egl_->display, &major, &minor))
            fail("no EGL display");
    }
    // No surface type: the context draws into framebuffer objects only (surfaceless Mesa offers
    // no window configurations).
    const EGLint config_attributes[] = {EGL_SURFACE_TYPE,
                                        0,
                                        EGL_RENDERABLE_TYPE,
                                        EGL_OPENGL_BIT,
                                        EGL_RED_SIZE,
                                        8,
                                        EGL_GREEN_SIZE,
                                        8,
                                        EGL_BLUE_SIZE,
                                        8,
                                        EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    if (!eglChooseConfig(egl_->display, config_attributes, &config, 1, &configs) || configs < 1)
    {
        eglTerminate(egl_->display);
        fail("no EGL configuration for desktop OpenGL");
    }
    if (!eglBindAPI(EGL_OPENGL_API))
    {
        eglTerminate(egl_->display);
        fail("EGL cannot bind desktop OpenGL");
    }
    const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                         3,
                                         EGL_CONTEXT_MINOR_VERSION,
                                         3,
                                         EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                         EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                         EGL_NONE};
    egl_->context = eglCreateContext(egl_->display, config, EGL_NO_CONTEXT, context_attributes);
    if (egl_->context == EGL_NO_CONTEXT)
    {
        eglTerminate(egl_->display);
        fail("no OpenGL 3.3 core context");
    }
    make_current();
}

OffscreenContext::~OffscreenContext()
{
    eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(egl_->display, egl_->context);
    // The display stays initialized: terminating it would end every other context on it, and
    // Mesa keeps one display per process anyway.
}

void OffscreenContext::make_current()
{
    if (!eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_->context))
        fail("the context cannot be made current without a surface");
}

std::string OffscreenContext::description() const
{
    return describe_current_context();
}

std::string describe_current_context()
{
    const auto text = [](GLenum name)
    {
        const auto* s = reinterpret_cast<const char*>(glGetString(name));
        return std::string(s ? s : "?");
    };
    return text(GL_VERSION) + ", " + text(GL_RENDERER);
}

int default_samples()
{
    const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const std::string renderer(r ? r : "");
    const bool software = renderer.find("llvmpipe") != std::string::npos ||
                          renderer.find("softpipe") != std::string::npos ||
                          renderer.find("Software") != std::string::npos;
    return software ? 0 : 4;
}

} // namespace colorsurf::render
