colorsurf_add_library(core
  SOURCES camera.cpp error.cpp half_edge_mesh.cpp line_breaks.cpp params.cpp scan_cloud.cpp tri_mesh.cpp
  DEPS Eigen3::Eigen TBB::tbb)
