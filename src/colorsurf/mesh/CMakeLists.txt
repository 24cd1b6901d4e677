colorsurf_add_library(mesh
  SOURCES triangulate.cpp normals.cpp checks.cpp
  DEPS colorsurf::core TBB::tbb)
