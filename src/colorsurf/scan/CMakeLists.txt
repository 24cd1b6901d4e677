colorsurf_add_library(scan
  SOURCES color_boundary.cpp simplify.cpp select.cpp spikes.cpp smooth.cpp outliers.cpp shapes.cpp organize.cpp
  DEPS colorsurf::core colorsurf::fit TBB::tbb)
