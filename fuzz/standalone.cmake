# Included by scripts/ci-fuzz.sh (CMAKE_PROJECT_INCLUDE, right after project()) while the top-level
# CMakeLists.txt does not add fuzz/ itself; the targets link `sievedem`, which is defined later in the
# same project (link items are resolved when the build system is generated).
if(SIEVEDEM_FUZZ)
  add_subdirectory(${CMAKE_CURRENT_LIST_DIR} ${CMAKE_BINARY_DIR}/fuzz)
endif()
