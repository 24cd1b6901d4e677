find_package(benchmark REQUIRED)
add_executable(colorsurf_bench main.cpp io_bench.cpp scan_bench.cpp mesh_bench.cpp holes_bench.cpp
               align_bench.cpp)
target_include_directories(colorsurf_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(colorsurf_bench PRIVATE colorsurf::colorsurf benchmark::benchmark
                      colorsurf_options)
if(COLORSURF_HAVE_RENDER)
  target_sources(colorsurf_bench PRIVATE render_bench.cpp)
  target_link_libraries(colorsurf_bench PRIVATE colorsurf::render)
endif()
if(COLORSURF_BUILD_PEERS)
  add_subdirectory(peers)
endif()
