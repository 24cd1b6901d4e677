# One libFuzzer target per reader. Build with the "fuzz" preset (clang); run with
# scripts/fuzz.sh, which the test command calls for a bounded time per target.
foreach(reader asc ply ptx pcd camera obj stl off wrl gltf las)
  add_executable(fuzz_${reader} ${reader}_fuzz.cpp)
  target_link_libraries(fuzz_${reader} PRIVATE colorsurf::io colorsurf_options)
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
endforeach()

# The pipeline file of `colorsurf process --pipeline` (parsed in pipeline/, not io/).
add_executable(fuzz_pipeline pipeline_fuzz.cpp)
target_link_libraries(fuzz_pipeline PRIVATE colorsurf::pipeline colorsurf_options)
target_link_options(fuzz_pipeline PRIVATE -fsanitize=fuzzer)

# Random small meshes through the mesh algorithms (smoothing, subdivision).
add_executable(fuzz_mesh mesh_fuzz.cpp)
target_link_libraries(fuzz_mesh PRIVATE colorsurf::mesh colorsurf_options)
target_link_options(fuzz_mesh PRIVATE -fsanitize=fuzzer)

# Random small point sets through the B-spline fits (curves, surfaces, resampled scan lines).
add_executable(fuzz_fit fit_fuzz.cpp)
target_link_libraries(fuzz_fit PRIVATE colorsurf::fit colorsurf_options)
target_link_options(fuzz_fit PRIVATE -fsanitize=fuzzer)
