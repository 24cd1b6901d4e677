# SPDX-License-Identifier: MIT
# What `cmake --install` puts beside the libraries and headers (colorsurf_add_library installs
# those): the CMake package (find_package(colorsurf) -> colorsurf::colorsurf, colorsurf::core,
# ...) and the pkg-config files. Paths are relative to the prefix, so an installed tree can be
# moved (cmake --install --prefix, the .deb's /usr).
include(CMakePackageConfigHelpers)

set(colorsurf_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/colorsurf)

install(EXPORT colorsurfTargets NAMESPACE colorsurf:: DESTINATION ${colorsurf_cmake_dir})
if(COLORSURF_HAVE_RENDER)
  install(EXPORT colorsurfRenderTargets NAMESPACE colorsurf:: DESTINATION ${colorsurf_cmake_dir})
endif()

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/colorsurfConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/colorsurfConfig.cmake
                              INSTALL_DESTINATION ${colorsurf_cmake_dir})
# 0.x: a minor release may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/colorsurfConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/colorsurfConfig.cmake
              ${PROJECT_BINARY_DIR}/colorsurfConfigVersion.cmake
        DESTINATION ${colorsurf_cmake_dir})

# pkg-config: the prefix is found from the .pc file's own place (${pcfiledir}), as many levels
# up as the pkgconfig folder is deep.
set(colorsurf_pc_dir ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
file(RELATIVE_PATH colorsurf_pc_prefix /${colorsurf_pc_dir} /)
string(REGEX REPLACE "/$" "" colorsurf_pc_prefix "${colorsurf_pc_prefix}")
configure_file(${CMAKE_CURRENT_LIST_DIR}/colorsurf.pc.in ${PROJECT_BINARY_DIR}/colorsurf.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/colorsurf.pc DESTINATION ${colorsurf_pc_dir})
if(COLORSURF_HAVE_RENDER)
  configure_file(${CMAKE_CURRENT_LIST_DIR}/colorsurf-render.pc.in
                 ${PROJECT_BINARY_DIR}/colorsurf-render.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/colorsurf-render.pc DESTINATION ${colorsurf_pc_dir})
endif()
