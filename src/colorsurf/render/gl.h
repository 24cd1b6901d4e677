// SPDX-License-Identifier: MIT
// The OpenGL 3.3 core entry points, as Debian's glvnd libOpenGL exports them (no loader).
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>
