# Unit tests (label `unit`): one *_test.cpp per source file, mirroring src/ and theory/.
include(GoogleTest)
file(GLOB_RECURSE SIEVEDEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(sievedem_tests ${SIEVEDEM_TEST_SOURCES})
target_link_libraries(sievedem_tests PRIVATE sievedem sievedem_theory GTest::gtest_main)
target_compile_definitions(sievedem_tests PRIVATE
  SIEVEDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SIEVEDEM_BINARY="$<TARGET_FILE:sievedem_cli>")
add_dependencies(sievedem_tests sievedem_cli)
gtest_discover_tests(sievedem_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The layering of src/ (tests/layout/check_layers.py): no folder includes a folder above it.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME layout.layers COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layers.py
           ${PROJECT_SOURCE_DIR}/src)
  set_tests_properties(layout.layers PROPERTIES LABELS unit)
endif()

# The Python package python/sievedem (load_run, load_sweep) on outputs its test makes with sievedem.
if(Python3_Interpreter_FOUND)
  add_test(NAME python.load COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python.load PROPERTIES LABELS unit
    ENVIRONMENT "SIEVEDEM_BINARY=$<TARGET_FILE:sievedem_cli>;PYTHONPATH=${PROJECT_SOURCE_DIR}/python")
endif()
