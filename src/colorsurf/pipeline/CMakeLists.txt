colorsurf_add_library(
    pipeline SOURCES pipeline.cpp job_file.cpp DEPS colorsurf::core colorsurf::scan colorsurf::mesh nlohmann_json::nlohmann_json)
