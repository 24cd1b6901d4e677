colorsurf_add_library(fit
  SOURCES basis.cpp evaluate.cpp fit_curve.cpp fit_surface.cpp patches.cpp
  DEPS colorsurf::core TBB::tbb)
