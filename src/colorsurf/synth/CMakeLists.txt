colorsurf_add_library(synth SOURCES synth.cpp depth_frame.cpp DEPS colorsurf::core TBB::tbb)
