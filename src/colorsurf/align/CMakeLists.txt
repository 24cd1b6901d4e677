colorsurf_add_library(align SOURCES icp.cpp DEPS colorsurf::core TBB::tbb)
