# Unit tests (label `unit`): one *_test.cpp per source file, mirroring src/ and theory/.
include(GoogleTest)
file(GLOB_RECURSE SIEVEDEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# The progress display is the command's own (src/cli), compiled in for its unit test.
add_executable(sievedem_tests ${SIEVEDEM_TEST_SOURCES} ${PROJECT_SOURCE_DIR}/src/cli/progress.cpp)
target_link_libraries(sievedem_tests PRIVATE sievedem sievedem_theory GTest::gtest_main fmt::fmt)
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
# It needs h5py, numpy and pytest: when the python3 found above lacks them (a pyenv shim, say), Debian's
# /usr/bin/python3 (scripts/install-deps.sh), which the plot calls of run and compare use as well.
if(Python3_Interpreter_FOUND)
  set(SIEVEDEM_PYTEST_PYTHON ${Python3_EXECUTABLE})
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import h5py, numpy, pytest"
                  RESULT_VARIABLE SIEVEDEM_PYTHON_MODULES OUTPUT_QUIET ERROR_QUIET)
  if(NOT SIEVEDEM_PYTHON_MODULES EQUAL 0 AND EXISTS /usr/bin/python3)
    set(SIEVEDEM_PYTEST_PYTHON /usr/bin/python3)
  endif()
  add_test(NAME python.load COMMAND ${SIEVEDEM_PYTEST_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python.load PROPERTIES LABELS unit
    ENVIRONMENT "SIEVEDEM_BINARY=$<TARGET_FILE:sievedem_cli>;PYTHONPATH=${PROJECT_SOURCE_DIR}/python")
endif()

# The viewers (label `long`): LAMMPS's read_dump reads the dump back, ParaView opens the XDMF with its
# three blocks. Debian's `lmp` (lammps) and `pvpython` (paraview); a missing one fails the test (the
# command named in its place exits 1 saying what to install), it never passes silently.
find_program(SIEVEDEM_PVPYTHON pvpython)
if(Python3_Interpreter_FOUND)
  add_test(NAME io.lammps_read_dump COMMAND ${SIEVEDEM_PYTEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/io/lammps_read_dump.py
           $<TARGET_FILE:sievedem_cli> ${CMAKE_CURRENT_BINARY_DIR}/lammps_read_dump)
  set_tests_properties(io.lammps_read_dump PROPERTIES LABELS long TIMEOUT 900)
endif()
if(SIEVEDEM_PVPYTHON)
  add_test(NAME io.paraview_xdmf COMMAND ${SIEVEDEM_PVPYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/io/paraview_xdmf.py
           $<TARGET_FILE:sievedem_cli> ${CMAKE_CURRENT_BINARY_DIR}/paraview_xdmf)
else()
  add_test(NAME io.paraview_xdmf COMMAND sh -c "echo 'io.paraview_xdmf: FAIL: pvpython not found (apt-get install paraview)' >&2; exit 1")
endif()
set_tests_properties(io.paraview_xdmf PROPERTIES LABELS long TIMEOUT 900)
