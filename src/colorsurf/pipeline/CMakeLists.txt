colorsurf_add_library(
    pipeline SOURCES job.cpp report.cpp summary.cpp delete.cpp job_file.cpp synth.cpp step.cpp steps/common.cpp
    steps/delete_broken_lines.cpp steps/despike.cpp steps/smooth.cpp steps/fit.cpp steps/simplify.cpp
    steps/mesh.cpp steps/smooth_mesh.cpp steps/subdivide.cpp steps/decimate.cpp steps/flip_normals.cpp steps/outliers.cpp DEPS colorsurf::core colorsurf::fit colorsurf::scan colorsurf::mesh colorsurf::synth nlohmann_json::nlohmann_json)
