colorsurf_add_library(core
  SOURCES bspline.cpp camera.cpp color.cpp depth_buffer.cpp error.cpp half_edge_mesh.cpp line_breaks.cpp memory.cpp params.cpp point_grid.cpp scan_cloud.cpp spacing.cpp tri_mesh.cpp transform.cpp
  DEPS Eigen3::Eigen TBB::tbb nanoflann::nanoflann)
