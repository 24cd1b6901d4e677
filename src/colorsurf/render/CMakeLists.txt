colorsurf_add_library(render
  SOURCES context.cpp framebuffer.cpp scene.cpp renderer.cpp orbit.cpp offscreen.cpp
  DEPS colorsurf::core OpenGL::OpenGL OpenGL::EGL)
