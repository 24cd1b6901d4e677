find_package(GTest REQUIRED)
include(GoogleTest)

add_library(colorsurf_test_support STATIC support/test_util.cpp)
target_include_directories(colorsurf_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(colorsurf_test_support PUBLIC colorsurf::colorsurf GTest::gtest GTest::gmock
                      PRIVATE colorsurf_options)
target_compile_definitions(colorsurf_test_support PUBLIC
  COLORSURF_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

add_executable(colorsurf_tests
  core/bspline_test.cpp
  core/channels_test.cpp
  core/scan_cloud_test.cpp
  core/camera_test.cpp
  core/half_edge_mesh_test.cpp
  core/line_breaks_test.cpp
  core/huge_pages_test.cpp
  core/memory_test.cpp
  core/progress_test.cpp
  core/params_test.cpp
  core/transform_test.cpp
  fit/basis_test.cpp
  fit/fit_curve_test.cpp
  fit/fit_surface_test.cpp
  fit/patches_test.cpp
  mesh/triangulate_test.cpp
  mesh/normals_test.cpp
  mesh/checks_test.cpp
  mesh/smooth_test.cpp
  mesh/subdivide_test.cpp
  mesh/metrics_test.cpp
  mesh/decimate_test.cpp
  mesh/fill_holes_test.cpp
  mesh/reconstruct_test.cpp
  io/asc_test.cpp
  io/ply_test.cpp
  io/ptx_test.cpp
  io/pcd_test.cpp
  io/io_test.cpp
  io/obj_test.cpp
  io/stl_test.cpp
  io/off_test.cpp
  io/vrml_test.cpp
  io/gltf_test.cpp
  io/las_test.cpp
  io/iges_test.cpp
  io/dxf_test.cpp
  io/pose_test.cpp
  synth/synth_test.cpp
  synth/depth_frame_test.cpp
  scan/color_boundary_test.cpp
  scan/simplify_test.cpp
  scan/select_test.cpp
  scan/spikes_test.cpp
  scan/smooth_test.cpp
  scan/outliers_test.cpp
  scan/shapes_test.cpp
  scan/organize_test.cpp
  pipeline/pipeline_test.cpp
  pipeline/transaction_test.cpp
  pipeline/real_scan_test.cpp
  pipeline/report_test.cpp
  pipeline/removed_test.cpp
  align/icp_test.cpp
  pipeline/route_test.cpp)
target_link_libraries(colorsurf_tests PRIVATE colorsurf_test_support GTest::gmock_main
                      colorsurf_options)
# Built in unity batches: GoogleTest, gmock and Eigen are parsed and their inline code generated
# a few times, not once per test file (each file took ~25 s alone, mostly that).
set_target_properties(colorsurf_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)
gtest_discover_tests(colorsurf_tests DISCOVERY_TIMEOUT 60)

if(COLORSURF_BUILD_CLI)
  add_executable(colorsurf_cli_tests cli/cli_test.cpp cli/adversarial_test.cpp cli/limits_test.cpp
                 cli/transform_test.cpp
                 cli/mutation_test.cpp cli/registry_test.cpp cli/one_truth_test.cpp
                 cli/removed_test.cpp
                 cli/register_test.cpp)
  target_link_libraries(colorsurf_cli_tests PRIVATE colorsurf_test_support GTest::gmock_main
                        colorsurf_options)
  target_compile_definitions(colorsurf_cli_tests PRIVATE
    COLORSURF_CLI="$<TARGET_FILE:colorsurf_cli>")
  add_dependencies(colorsurf_cli_tests colorsurf_cli)
  gtest_discover_tests(colorsurf_cli_tests DISCOVERY_TIMEOUT 60)
endif()

# Our written meshes must load in another library: assimp, when installed.
find_package(assimp QUIET)
if(assimp_FOUND)
  add_executable(colorsurf_assimp_tests io/assimp_test.cpp)
  target_link_libraries(colorsurf_assimp_tests PRIVATE colorsurf_test_support GTest::gmock_main
                        assimp::assimp colorsurf_options)
  gtest_discover_tests(colorsurf_assimp_tests DISCOVERY_TIMEOUT 60)
endif()

# Our IGES files must load in OpenCASCADE's reader, with the geometry we wrote (issue 14; the
# DXF files' ezdxf audit is in io/dxf_test.cpp). Not in the sanitizer build: OCCT is not
# instrumented.
if(NOT COLORSURF_SANITIZE)
  find_package(OpenCASCADE QUIET)
endif()
if(OpenCASCADE_FOUND AND NOT COLORSURF_SANITIZE)
  add_executable(colorsurf_occt_tests io/occt_iges_test.cpp)
  target_include_directories(colorsurf_occt_tests SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
  target_link_libraries(colorsurf_occt_tests PRIVATE colorsurf_test_support GTest::gmock_main
                        colorsurf::fit TKIGES TKXSBase TKBRep TKGeomBase TKG3d TKG2d TKMath
                        TKernel colorsurf_options)
  gtest_discover_tests(colorsurf_occt_tests DISCOVERY_TIMEOUT 60)
endif()

# The whole job as a user runs it, with its files in real readers and report.html in a headless
# browser (issue 30). Release build only: each run is a whole job, the sanitizer build runs the
# sample's job in colorsurf_cli_tests, and OCCT is not instrumented.
if(COLORSURF_BUILD_CLI AND NOT COLORSURF_SANITIZE)
  add_executable(colorsurf_process_tests cli/process_test.cpp)
  target_link_libraries(colorsurf_process_tests PRIVATE colorsurf_test_support GTest::gmock_main
                        colorsurf_options)
  target_compile_definitions(colorsurf_process_tests PRIVATE
    COLORSURF_CLI="$<TARGET_FILE:colorsurf_cli>")
  if(assimp_FOUND)
    target_link_libraries(colorsurf_process_tests PRIVATE assimp::assimp)
    target_compile_definitions(colorsurf_process_tests PRIVATE COLORSURF_WITH_ASSIMP)
  endif()
  if(OpenCASCADE_FOUND)
    target_include_directories(colorsurf_process_tests SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
    target_link_libraries(colorsurf_process_tests PRIVATE TKIGES TKXSBase TKBRep TKGeomBase
                          TKG3d TKG2d TKMath TKernel)
    target_compile_definitions(colorsurf_process_tests PRIVATE COLORSURF_WITH_OCCT)
  endif()
  add_dependencies(colorsurf_process_tests colorsurf_cli)
  gtest_discover_tests(colorsurf_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# render/ and the viewer, when built: offscreen pictures (EGL) in-process; the viewer and
# `colorsurf render` as a user runs them (offscreen, and in a window under Xvfb).
if(COLORSURF_HAVE_RENDER)
  add_executable(colorsurf_render_tests render/render_test.cpp)
  target_link_libraries(colorsurf_render_tests PRIVATE colorsurf_test_support colorsurf::render
                        GTest::gmock_main colorsurf_options)
  # Mesa keeps its allocations to the end of the process: not leaks of ours.
  gtest_discover_tests(colorsurf_render_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  if(TARGET colorsurf_view AND COLORSURF_BUILD_CLI)
    add_executable(colorsurf_viewer_tests viewer/viewer_test.cpp)
    target_link_libraries(colorsurf_viewer_tests PRIVATE colorsurf_test_support
                          GTest::gmock_main colorsurf_options)
    target_compile_definitions(colorsurf_viewer_tests PRIVATE
      COLORSURF_CLI="$<TARGET_FILE:colorsurf_cli>" COLORSURF_VIEW="$<TARGET_FILE:colorsurf_view>")
    add_dependencies(colorsurf_viewer_tests colorsurf_cli colorsurf_view)
    gtest_discover_tests(colorsurf_viewer_tests DISCOVERY_TIMEOUT 60
                         PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endif()
endif()

add_subdirectory(install)
