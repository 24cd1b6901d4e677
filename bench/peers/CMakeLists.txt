# Side-by-side benchmarks against peer libraries, built only when they are installed
# (scripts/setup.sh --peers). Each runs the same operation on the same data in one process.
find_package(Open3D QUIET)
if(Open3D_FOUND)
  add_executable(colorsurf_peers_open3d ../main.cpp open3d_bench.cpp)
  target_include_directories(colorsurf_peers_open3d PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_link_libraries(colorsurf_peers_open3d PRIVATE colorsurf::colorsurf benchmark::benchmark
                        Open3D::Open3D)
  message(STATUS "colorsurf: Open3D ${Open3D_VERSION} found, building bench/peers/open3d_bench")
  add_executable(colorsurf_peers_open3d_holes ../main.cpp open3d_holes_bench.cpp)
  target_include_directories(colorsurf_peers_open3d_holes PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_link_libraries(colorsurf_peers_open3d_holes PRIVATE colorsurf::colorsurf
                        benchmark::benchmark Open3D::Open3D)
  # Unorganized clouds (issue 31): reconstruct against Open3D's Poisson and ball pivoting.
  add_executable(colorsurf_open3d_reconstruct open3d_reconstruct.cpp)
  target_link_libraries(colorsurf_open3d_reconstruct PRIVATE colorsurf::colorsurf Open3D::Open3D
                        colorsurf_options)
  # The whole job as a chain of Open3D calls, a program of its own (bench/process_bench.sh).
  add_executable(colorsurf_open3d_chain open3d_chain.cpp)
  target_link_libraries(colorsurf_open3d_chain PRIVATE Open3D::Open3D colorsurf_options)
else()
  message(STATUS "colorsurf: Open3D not found, skipping its side-by-side benchmark")
endif()

find_package(PCL 1.10 QUIET COMPONENTS common filters kdtree)
if(PCL_FOUND)
  add_executable(colorsurf_peers_pcl ../main.cpp pcl_bench.cpp)
  target_include_directories(colorsurf_peers_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_include_directories(colorsurf_peers_pcl PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_compile_definitions(colorsurf_peers_pcl PRIVATE ${PCL_DEFINITIONS})
  target_link_libraries(colorsurf_peers_pcl PRIVATE colorsurf::colorsurf benchmark::benchmark
                        ${PCL_LIBRARIES})
  message(STATUS "colorsurf: PCL ${PCL_VERSION} found, building bench/peers/pcl_bench")
else()
  message(STATUS "colorsurf: PCL not found, skipping its side-by-side benchmark")
endif()

# OrganizedFastMesh lives in PCL's surface module; find_package(PCL COMPONENTS surface) drags in
# VTK's MPI targets, so link the one library directly next to the components found above.
find_library(COLORSURF_PCL_SURFACE pcl_surface)
if(PCL_FOUND AND COLORSURF_PCL_SURFACE)
  add_executable(colorsurf_peers_pcl_mesh ../main.cpp pcl_mesh_bench.cpp)
  target_include_directories(colorsurf_peers_pcl_mesh SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_include_directories(colorsurf_peers_pcl_mesh PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_compile_definitions(colorsurf_peers_pcl_mesh PRIVATE ${PCL_DEFINITIONS})
  target_link_libraries(colorsurf_peers_pcl_mesh PRIVATE colorsurf::colorsurf
                        benchmark::benchmark ${COLORSURF_PCL_SURFACE} ${PCL_LIBRARIES})
  message(STATUS "colorsurf: PCL surface found, building bench/peers/pcl_mesh_bench")
endif()

find_package(OpenMesh QUIET)
if(OpenMesh_FOUND OR TARGET OpenMeshTools)
  add_executable(colorsurf_peers_openmesh ../main.cpp openmesh_bench.cpp)
  target_include_directories(colorsurf_peers_openmesh PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_link_libraries(colorsurf_peers_openmesh PRIVATE colorsurf::colorsurf benchmark::benchmark
                        OpenMeshTools OpenMeshCore)
  message(STATUS "colorsurf: OpenMesh found, building bench/peers/openmesh_bench")
else()
  message(STATUS "colorsurf: OpenMesh not found, skipping its side-by-side benchmark")
endif()

# CGAL is header-only on Debian 12 (libcgal-dev); smooth_shape needs Eigen, found above.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(colorsurf_peers_cgal ../main.cpp cgal_bench.cpp)
  target_include_directories(colorsurf_peers_cgal PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_link_libraries(colorsurf_peers_cgal PRIVATE colorsurf::colorsurf benchmark::benchmark
                        CGAL::CGAL Eigen3::Eigen)
  message(STATUS "colorsurf: CGAL ${CGAL_VERSION} found, building bench/peers/cgal_bench")
  add_executable(colorsurf_peers_cgal_holes ../main.cpp cgal_holes_bench.cpp)
  target_include_directories(colorsurf_peers_cgal_holes PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_link_libraries(colorsurf_peers_cgal_holes PRIVATE colorsurf::colorsurf
                        benchmark::benchmark CGAL::CGAL Eigen3::Eigen)
else()
  message(STATUS "colorsurf: CGAL not found, skipping its side-by-side benchmark")
endif()

# meshoptimizer 0.18 (libmeshoptimizer-dev): its simplifier against our decimation.
find_package(meshoptimizer QUIET)
if(meshoptimizer_FOUND)
  add_executable(colorsurf_peers_meshopt ../main.cpp meshopt_bench.cpp)
  target_include_directories(colorsurf_peers_meshopt PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_link_libraries(colorsurf_peers_meshopt PRIVATE colorsurf::colorsurf benchmark::benchmark
                        meshoptimizer::meshoptimizer)
  add_executable(colorsurf_meshopt_decimate meshopt_decimate.cpp)
  target_link_libraries(colorsurf_meshopt_decimate PRIVATE colorsurf::colorsurf
                        meshoptimizer::meshoptimizer)
  message(STATUS "colorsurf: meshoptimizer found, building bench/peers/meshopt_bench")
else()
  message(STATUS "colorsurf: meshoptimizer not found, skipping its side-by-side benchmark")
endif()

# OpenCASCADE 7.6 (libocct-modeling-algorithms-dev): GeomAPI_PointsToBSpline(Surface) and its
# engine AppDef_BSplineCompute against our B-spline fits (issue 14).
find_package(OpenCASCADE QUIET)
if(OpenCASCADE_FOUND)
  add_executable(colorsurf_peers_occt ../main.cpp occt_bench.cpp)
  target_include_directories(colorsurf_peers_occt SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
  target_include_directories(colorsurf_peers_occt PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_link_libraries(colorsurf_peers_occt PRIVATE colorsurf::colorsurf benchmark::benchmark
                        TKGeomAlgo TKGeomBase TKG3d TKG2d TKMath TKernel colorsurf_options)
  message(STATUS "colorsurf: OpenCASCADE ${OpenCASCADE_VERSION} found, building "
                 "bench/peers/occt_bench")
else()
  message(STATUS "colorsurf: OpenCASCADE not found, skipping its side-by-side benchmark")
endif()

# RANSAC planes (issue 31): find_shapes against Open3D's SegmentPlane and PCL's SACSegmentation,
# one program per peer from the same source.
if(Open3D_FOUND)
  add_executable(colorsurf_ransac_open3d ransac_planes.cpp)
  target_compile_definitions(colorsurf_ransac_open3d PRIVATE COLORSURF_PEER_OPEN3D)
  target_link_libraries(colorsurf_ransac_open3d PRIVATE colorsurf::colorsurf Open3D::Open3D)
endif()
find_library(COLORSURF_PCL_SEGMENTATION pcl_segmentation)
find_library(COLORSURF_PCL_SAMPLE_CONSENSUS pcl_sample_consensus)
if(PCL_FOUND AND COLORSURF_PCL_SEGMENTATION AND COLORSURF_PCL_SAMPLE_CONSENSUS)
  add_executable(colorsurf_ransac_pcl ransac_planes.cpp)
  target_include_directories(colorsurf_ransac_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(colorsurf_ransac_pcl PRIVATE COLORSURF_PEER_PCL ${PCL_DEFINITIONS})
  target_link_libraries(colorsurf_ransac_pcl PRIVATE colorsurf::colorsurf
                        ${COLORSURF_PCL_SEGMENTATION} ${COLORSURF_PCL_SAMPLE_CONSENSUS}
                        ${PCL_LIBRARIES})
endif()

# ICP registration (issue 31): Open3D's and PCL's on the input of bench/align_bench.cpp.
if(Open3D_FOUND)
  add_executable(colorsurf_peers_icp_open3d ../main.cpp icp_open3d_bench.cpp)
  target_include_directories(colorsurf_peers_icp_open3d PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_link_libraries(colorsurf_peers_icp_open3d PRIVATE colorsurf::colorsurf
                        benchmark::benchmark Open3D::Open3D)
endif()
# As for pcl_surface above: the two libraries directly, not their components (VTK's MPI).
find_library(COLORSURF_PCL_REGISTRATION pcl_registration)
find_library(COLORSURF_PCL_FEATURES pcl_features)
find_package(OpenMP QUIET)
if(PCL_FOUND AND COLORSURF_PCL_REGISTRATION AND COLORSURF_PCL_FEATURES AND OpenMP_CXX_FOUND)
  add_executable(colorsurf_peers_icp_pcl ../main.cpp icp_pcl_bench.cpp)
  target_include_directories(colorsurf_peers_icp_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_include_directories(colorsurf_peers_icp_pcl PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_compile_definitions(colorsurf_peers_icp_pcl PRIVATE ${PCL_DEFINITIONS})
  target_link_libraries(colorsurf_peers_icp_pcl PRIVATE colorsurf::colorsurf benchmark::benchmark
                        ${COLORSURF_PCL_REGISTRATION} ${COLORSURF_PCL_FEATURES} ${PCL_LIBRARIES}
                        OpenMP::OpenMP_CXX)
endif()
