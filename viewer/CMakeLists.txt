# colorsurf-view: GLFW + Dear ImGui over render/ and pipeline/ (Debian: libglfw3-dev, libimgui-dev).
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
add_executable(colorsurf_view main.cpp app.cpp ui.cpp session.cpp script.cpp)
set_target_properties(colorsurf_view PROPERTIES OUTPUT_NAME colorsurf-view)
target_include_directories(colorsurf_view PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(colorsurf_view PRIVATE colorsurf::colorsurf colorsurf::render glfw
                      PkgConfig::IMGUI PkgConfig::STB CLI11::CLI11 fmt::fmt ${CMAKE_DL_LIBS}
                      colorsurf_options)
install(TARGETS colorsurf_view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
