# The installed package as a user gets it (issue 30): examples/consumer against
# `cmake --install` through find_package and through pkg-config, and the .deb of
# `cpack -G DEB`. Not in the sanitizer and fuzzer builds: the installed libraries would carry
# the instrumentation the consumer does not link. The consumers share one installed prefix (a
# fixture, removed after them); each check builds in a temporary directory of its own.
if(COLORSURF_SANITIZE OR COLORSURF_BUILD_FUZZ OR NOT COLORSURF_BUILD_CLI)
  return()
endif()

set(prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
function(colorsurf_install_test name check)
  add_test(NAME Install.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${check} ${prefix}
                   ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION} ${CMAKE_COMMAND}
                   ${CMAKE_CPACK_COMMAND} ${CMAKE_CXX_COMPILER} "${CMAKE_GENERATOR}"
                   "${CMAKE_MAKE_PROGRAM}")
  set_tests_properties(Install.${name} PROPERTIES LABELS install TIMEOUT 300 ${ARGN})
endfunction()

# cmake --install and cpack both write the build's install_manifest.txt: one at a time.
colorsurf_install_test(Prefix install FIXTURES_SETUP colorsurf_installed
                       RESOURCE_LOCK colorsurf_install_manifest)
colorsurf_install_test(AFindPackageConsumerBuildsAndRuns cmake
                       FIXTURES_REQUIRED colorsurf_installed)
colorsurf_install_test(APkgConfigConsumerBuildsAndRuns pkg-config
                       FIXTURES_REQUIRED colorsurf_installed)
colorsurf_install_test(TheDebRunsFromACleanDirectory deb RESOURCE_LOCK colorsurf_install_manifest)
add_test(NAME Install.PrefixRemoved COMMAND ${CMAKE_COMMAND} -E rm -rf ${prefix})
set_tests_properties(Install.PrefixRemoved PROPERTIES LABELS install
                     FIXTURES_CLEANUP colorsurf_installed)
