find_package(benchmark REQUIRED)
add_executable(colorsurf_bench main.cpp io_bench.cpp scan_bench.cpp mesh_bench.cpp)
target_include_directories(colorsurf_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(colorsurf_bench PRIVATE colorsurf::colorsurf benchmark::benchmark
                      colorsurf_options)
if(COLORSURF_BUILD_PEERS)
  add_subdirectory(peers)
endif()
