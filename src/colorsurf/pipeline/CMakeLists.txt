colorsurf_add_library(
    pipeline SOURCES job.cpp report.cpp report_html.cpp report_assets.cpp summary.cpp delete.cpp
    job_file.cpp synth.cpp step.cpp simplification_comparison.cpp process.cpp steps/common.cpp
    # the registered steps, one a line
    steps/organize.cpp
    steps/transform.cpp
    steps/delete_region.cpp
    steps/delete_broken_lines.cpp
    steps/despike.cpp
    steps/smooth.cpp
    steps/fit.cpp
    steps/simplify.cpp
    steps/mesh.cpp
    steps/smooth_mesh.cpp
    steps/subdivide.cpp
    steps/decimate.cpp
    steps/fill_holes.cpp
    steps/flip_normals.cpp
    steps/outliers.cpp
    steps/planes.cpp
    steps/reconstruct.cpp
    DEPS colorsurf::core colorsurf::fit colorsurf::scan colorsurf::mesh colorsurf::synth nlohmann_json::nlohmann_json)

# The report's 3D view: three.js from Debian's libjs-three, taken into the library at build time.
set(COLORSURF_THREE_JS_DIR "/usr/share/javascript/three" CACHE PATH
    "three.js (Debian: libjs-three) for the 3D view of process's report.html")
set(three_js "${COLORSURF_THREE_JS_DIR}/three.min.js")
set(orbit_js "${COLORSURF_THREE_JS_DIR}/examples/js/controls/OrbitControls.js")
if(EXISTS "${three_js}" AND EXISTS "${orbit_js}")
  get_filename_component(three_js "${three_js}" REALPATH)
  get_filename_component(orbit_js "${orbit_js}" REALPATH)
  set_source_files_properties(report_assets.cpp PROPERTIES
    COMPILE_DEFINITIONS "COLORSURF_THREE_JS=\"${three_js}\";COLORSURF_ORBIT_CONTROLS_JS=\"${orbit_js}\""
    OBJECT_DEPENDS "${three_js};${orbit_js}")
  message(STATUS "colorsurf: report.html's 3D view with ${three_js}")
else()
  message(STATUS "colorsurf: no three.js in ${COLORSURF_THREE_JS_DIR} (libjs-three): report.html without its 3D view")
endif()
