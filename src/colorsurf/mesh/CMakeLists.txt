colorsurf_add_library(mesh
  SOURCES triangulate.cpp normals.cpp checks.cpp adjacency.cpp smooth.cpp subdivide.cpp
  DEPS colorsurf::core TBB::tbb)
