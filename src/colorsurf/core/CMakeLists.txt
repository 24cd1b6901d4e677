colorsurf_add_library(core
  SOURCES camera.cpp error.cpp scan_cloud.cpp tri_mesh.cpp
  DEPS Eigen3::Eigen)
