# SPDX-License-Identifier: MIT
# cpack -G DEB (from the build directory): colorsurf_<version>_amd64.deb with what
# `cmake --install` installs, under /usr.
set(COLORSURF_PACKAGE_MAINTAINER
    "colorsurf maintainers <maintainers@users.noreply.colorsurf.example>"
    CACHE STRING "The .deb's Maintainer field")

set(CPACK_PACKAGE_NAME colorsurf)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "${COLORSURF_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "color 3D laser scans to clean, light, color-faithful meshes and CAD surfaces")
set(CPACK_PACKAGE_DESCRIPTION [[
colorsurf reads color 3D laser scans and depth frames (ASC, PLY, PTX, PCD,
OBJ, STL, OFF, VRML, glTF), cleans them along their scan lines (broken lines,
spikes, smoothing, color-boundary simplification), meshes them, decimates the
mesh keeping its colors, and fits B-spline curves and surfaces (IGES, DXF).

The package holds the colorsurf command-line tool, the colorsurf-view viewer
where it was built, and the C++20 static libraries with their headers, CMake
package (find_package(colorsurf)) and pkg-config file (colorsurf.pc).]])
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT) # colorsurf_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)

# Depends: the shared libraries the tools load, as dpkg-shlibdeps finds them (it needs dpkg-dev
# and file); without it, the same list as dpkg-shlibdeps gives on Debian 12.
find_program(COLORSURF_DPKG_SHLIBDEPS dpkg-shlibdeps)
find_program(COLORSURF_FILE file)
if(COLORSURF_DPKG_SHLIBDEPS AND COLORSURF_FILE)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  set(colorsurf_depends "libc6 (>= 2.35)" "libgcc-s1 (>= 3.0)" "libstdc++6 (>= 11)"
      "libtbb12 (>= 2021.4.0)" "libfmt9 (>= 9.1.0+ds1)" "libstb0 (>= 0.0~git20180212.15.e6afb9c)")
  if(COLORSURF_HAVE_RENDER)
    list(APPEND colorsurf_depends libopengl0 libegl1)
  endif()
  if(TARGET colorsurf_view)
    list(APPEND colorsurf_depends "libglfw3 (>= 3.3)")
  endif()
  list(JOIN colorsurf_depends ", " CPACK_DEBIAN_PACKAGE_DEPENDS)
endif()

# Recommends: what a build against the package needs besides it. The headers include Eigen,
# nanoflann and nlohmann-json, the static libraries pass TBB and stb on to the consumer's link,
# and colorsurfConfig.cmake finds stb through pkg-config. Not Depends: the tools need none of it,
# so `apt install ./colorsurf_*.deb` brings these by default and a machine that only runs the
# tools leaves them out (--no-install-recommends). Suggests: cmake, and the OpenGL headers that
# only a consumer of colorsurf::render needs (GL/glcorearb.h).
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
    "libeigen3-dev (>= 3.3), libnanoflann-dev, nlohmann-json3-dev (>= 3), libtbb-dev, \
libstb-dev, pkg-config")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "cmake (>= 3.21)")
if(COLORSURF_HAVE_RENDER)
  string(APPEND CPACK_DEBIAN_PACKAGE_SUGGESTS ", libopengl-dev, libegl-dev, libgl-dev")
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_SOURCE_GENERATOR "")
include(CPack)
