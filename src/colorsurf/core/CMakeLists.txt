colorsurf_add_library(core
  SOURCES bspline.cpp camera.cpp error.cpp half_edge_mesh.cpp line_breaks.cpp params.cpp scan_cloud.cpp tri_mesh.cpp
  DEPS Eigen3::Eigen TBB::tbb)
