# SPDX-License-Identifier: MIT
# colorsurf: color 3D laser scans to clean, light, color-faithful meshes and CAD surfaces.
cmake_minimum_required(VERSION 3.21)
project(colorsurf VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(COLORSURF_BUILD_TESTS "Build the GoogleTest suite" ON)
option(COLORSURF_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(COLORSURF_BUILD_PEERS "Build bench/peers when the peer libraries are installed" ON)
option(COLORSURF_BUILD_CLI "Build the colorsurf command-line tool" ON)
option(COLORSURF_BUILD_RENDER "Build render/, colorsurf render and colorsurf-view when OpenGL, EGL, GLFW and Dear ImGui are installed" ON)
option(COLORSURF_BUILD_FUZZ "Build the libFuzzer targets (clang only)" OFF)
option(COLORSURF_WERROR "Treat warnings as errors" OFF)
option(COLORSURF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nanoflann REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb) # Debian's libstb-dev: PNG, JPEG, BMP

# Warnings and sanitizers apply to the project's own targets only.
add_library(colorsurf_options INTERFACE)
target_compile_options(colorsurf_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wno-missing-field-initializers)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false -Wrestrict positives on "literal" + std::string at -O3 (GCC bug 105651).
  target_compile_options(colorsurf_options INTERFACE -Wno-restrict)
endif()
# Nothing here reads errno after a math call; without this, GCC keeps a scalar branch to libm
# around every sqrt, and no loop with a sqrt vectorizes.
target_compile_options(colorsurf_options INTERFACE -fno-math-errno)
if(COLORSURF_WERROR)
  target_compile_options(colorsurf_options INTERFACE -Werror)
endif()
if(COLORSURF_SANITIZE)
  target_compile_options(colorsurf_options INTERFACE -fsanitize=address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(colorsurf_options INTERFACE -fsanitize=address,undefined)
endif()
if(COLORSURF_BUILD_FUZZ)
  target_compile_options(colorsurf_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-omit-frame-pointer)
  target_link_options(colorsurf_options INTERFACE -fsanitize=address,undefined)
endif()

# colorsurf_add_library(NAME SOURCES... DEPS ...): one static library per src/colorsurf folder,
# installed with the folder's headers as include/colorsurf/NAME/ and exported as colorsurf::NAME
# in the export set colorsurf_export_set names.
set(colorsurf_export_set colorsurfTargets)
function(colorsurf_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(colorsurf_${name} STATIC ${ARG_SOURCES})
  add_library(colorsurf::${name} ALIAS colorsurf_${name})
  set_target_properties(colorsurf_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(colorsurf_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(colorsurf_${name} PUBLIC cxx_std_20) # the headers are C++20
  # The warnings and sanitizers are the project's own: not passed on to a consumer.
  target_link_libraries(colorsurf_${name} PUBLIC ${ARG_DEPS}
                        PRIVATE $<BUILD_INTERFACE:colorsurf_options>)
  install(TARGETS colorsurf_${name} EXPORT ${colorsurf_export_set}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/colorsurf/${name} FILES_MATCHING PATTERN "*.h")
endfunction()

add_subdirectory(src/colorsurf/core)
add_subdirectory(src/colorsurf/io)
add_subdirectory(src/colorsurf/fit)
add_subdirectory(src/colorsurf/scan)
add_subdirectory(src/colorsurf/mesh)
add_subdirectory(src/colorsurf/synth)
add_subdirectory(src/colorsurf/align)
add_subdirectory(src/colorsurf/pipeline)

# render/ and the viewer need OpenGL 3.3 and EGL (Debian: libegl-dev, libopengl-dev, Mesa); the
# library, the CLI's other commands and their tests build without them.
set(COLORSURF_HAVE_RENDER OFF)
if(COLORSURF_BUILD_RENDER)
  set(OpenGL_GL_PREFERENCE GLVND)
  find_package(OpenGL COMPONENTS OpenGL EGL)
  if(OpenGL_OpenGL_FOUND AND OpenGL_EGL_FOUND)
    set(COLORSURF_HAVE_RENDER ON)
    # An export set of its own: a consumer without OpenGL still finds the other libraries.
    set(colorsurf_export_set colorsurfRenderTargets)
    add_subdirectory(src/colorsurf/render)
    set(colorsurf_export_set colorsurfTargets)
  else()
    message(STATUS "colorsurf: no OpenGL/EGL found, building without render/ and the viewer")
  endif()
endif()

add_library(colorsurf INTERFACE)
add_library(colorsurf::colorsurf ALIAS colorsurf)
target_link_libraries(colorsurf INTERFACE colorsurf::core colorsurf::io colorsurf::fit colorsurf::scan
                      colorsurf::mesh colorsurf::synth colorsurf::align colorsurf::pipeline)
install(TARGETS colorsurf EXPORT colorsurfTargets)

if(COLORSURF_BUILD_CLI)
  add_subdirectory(cli)
endif()
if(COLORSURF_HAVE_RENDER)
  find_package(glfw3 3.3 QUIET)
  pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
  if(glfw3_FOUND AND IMGUI_FOUND)
    add_subdirectory(viewer)
  else()
    message(STATUS "colorsurf: no GLFW or Dear ImGui found, building without colorsurf-view")
  endif()
endif()
if(COLORSURF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(COLORSURF_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(COLORSURF_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# cmake --install: headers, libraries, tools, colorsurfConfig.cmake, colorsurf.pc; cpack -G DEB.
include(cmake/install.cmake)
include(cmake/package.cmake)
