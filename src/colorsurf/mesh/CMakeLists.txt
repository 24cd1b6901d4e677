colorsurf_add_library(mesh
  SOURCES triangulate.cpp normals.cpp checks.cpp adjacency.cpp smooth.cpp subdivide.cpp
  metrics.cpp quadric.cpp fans.cpp zip_cracks.cpp decimate.cpp fill_holes.cpp reconstruct.cpp
  DEPS colorsurf::core TBB::tbb)

# reconstruct.cpp, the one source that includes CGAL (Debian libcgal-dev 5.5, header-only): its
# exact numbers from Boost's headers instead of GMP and MPFR (CGAL_DISABLE_GMP), so the static
# library passes no new dependency on to a consumer's link; CGAL's -frounding-math for its
# interval arithmetic, on this source only. Without CGAL the reconstruct step says so.
set(CGAL_DISABLE_GMP ON)
find_package(CGAL 5 QUIET)
if(CGAL_FOUND)
  set(cgal_include_dirs ${CGAL_INCLUDE_DIRS})
  list(REMOVE_ITEM cgal_include_dirs /usr/include) # a system directory as -isystem hides libc's
  set_source_files_properties(reconstruct.cpp PROPERTIES
    COMPILE_DEFINITIONS "COLORSURF_WITH_CGAL;CGAL_DISABLE_GMP=1"
    INCLUDE_DIRECTORIES "${cgal_include_dirs}"
    COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-frounding-math>")
  message(STATUS "colorsurf: reconstruct with CGAL ${CGAL_VERSION}")
else()
  message(STATUS "colorsurf: no CGAL (libcgal-dev): the reconstruct step is unavailable")
endif()
