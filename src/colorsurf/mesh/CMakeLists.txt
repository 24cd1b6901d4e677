colorsurf_add_library(mesh
  SOURCES triangulate.cpp normals.cpp checks.cpp adjacency.cpp smooth.cpp subdivide.cpp
  metrics.cpp quadric.cpp fans.cpp zip_cracks.cpp decimate.cpp fill_holes.cpp
  DEPS colorsurf::core TBB::tbb)
