# One libFuzzer target per reader. Build with the "fuzz" preset (clang); run with
# scripts/fuzz.sh, which the test command calls for a bounded time per target.
foreach(reader asc ply ptx pcd camera)
  add_executable(fuzz_${reader} ${reader}_fuzz.cpp)
  target_link_libraries(fuzz_${reader} PRIVATE colorsurf::io colorsurf_options)
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
endforeach()
