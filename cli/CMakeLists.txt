find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
add_executable(colorsurf_cli main.cpp common.cpp commands/info.cpp commands/convert.cpp
               commands/synth.cpp commands/process.cpp commands/steps.cpp
               commands/outliers.cpp commands/delete.cpp
               commands/simplify.cpp commands/mesh.cpp commands/camera.cpp commands/compare.cpp
               commands/decimate.cpp commands/fit.cpp commands/merge.cpp commands/transform.cpp
               commands/register.cpp
               step_command.cpp)
set_target_properties(colorsurf_cli PROPERTIES OUTPUT_NAME colorsurf)
target_link_libraries(colorsurf_cli PRIVATE colorsurf::colorsurf CLI11::CLI11 fmt::fmt TBB::tbb
                      colorsurf_options)
target_compile_definitions(colorsurf_cli PRIVATE COLORSURF_VERSION="${PROJECT_VERSION}")
if(COLORSURF_HAVE_RENDER)
  target_sources(colorsurf_cli PRIVATE commands/render.cpp)
  target_link_libraries(colorsurf_cli PRIVATE colorsurf::render)
  target_compile_definitions(colorsurf_cli PRIVATE COLORSURF_WITH_RENDER)
endif()
# Every command file instantiates the same CLI11 and nlohmann-json code (~30 s a file, ~100 s
# under the sanitizers, nearly all of it the same inline functions); built as two unity batches it
# is generated twice instead of thirteen times.
set_target_properties(colorsurf_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)
install(TARGETS colorsurf_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
