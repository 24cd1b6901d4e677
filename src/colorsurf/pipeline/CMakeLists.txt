colorsurf_add_library(
    pipeline SOURCES pipeline.cpp DEPS colorsurf::core colorsurf::scan nlohmann_json::nlohmann_json)
