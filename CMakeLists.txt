cmake_minimum_required(VERSION 3.18)
project(sievedem VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(SIEVEDEM_OPENMP "Parallelise the force loop with OpenMP" ON)
option(SIEVEDEM_BENCH "Build the Google Benchmark kernels in bench/" OFF)
option(SIEVEDEM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SIEVEDEM_FUZZ "Build the libFuzzer targets in fuzz/ (clang; scripts/ci-fuzz.sh)" OFF)
option(SIEVEDEM_NATIVE "Compile for this machine's processor (-march=native -ffp-contract=off): faster; the binary may not run on another processor" OFF)

# The instruction set the code is compiled for, recorded in every run's provenance (build_info):
# the -march GCC resolves (x86-64 by default; the processor's name with SIEVEDEM_NATIVE). A native
# build keeps a·b + c as two roundings (-ffp-contract=off: no fused multiply-adds, which GCC would
# otherwise form wherever the processor has them), so that the same operations give the same bits
# as the default build where the code does not depend on the vector width (the thesis scene's
# outputs compare equal byte for byte; Eigen's reductions over dynamic sizes sum in packets of the
# vector width, so not every path is guaranteed). The provenance keeps the two apart, and a report
# does not mix them (make_report.py compares the whole provenance).
if(SIEVEDEM_NATIVE)
  add_compile_options(-march=native -ffp-contract=off)
endif()
set(SIEVEDEM_TARGET "unknown")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(march_flags "")
  if(SIEVEDEM_NATIVE)
    set(march_flags -march=native)
  endif()
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} ${march_flags} -Q --help=target
                  OUTPUT_VARIABLE target_help ERROR_QUIET RESULT_VARIABLE target_rc)
  if(target_rc EQUAL 0 AND target_help MATCHES "-march=[ \t]+([^ \t\r\n]+)")
    set(SIEVEDEM_TARGET "${CMAKE_MATCH_1}")
  endif()
elseif(NOT SIEVEDEM_NATIVE)
  set(SIEVEDEM_TARGET "default")
endif()
if(SIEVEDEM_NATIVE)
  set(SIEVEDEM_TARGET "${SIEVEDEM_TARGET} (-march=native -ffp-contract=off)")
endif()

if(SIEVEDEM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency comes from Debian's packages (see scripts/install-deps.sh).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GSL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(SUNDIALS 6 REQUIRED)
find_package(toml11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(GTest REQUIRED)
if(SIEVEDEM_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
endif()

add_subdirectory(theory)
add_subdirectory(src)

enable_testing()
add_subdirectory(tests)
add_subdirectory(verification)
if(SIEVEDEM_BENCH)
  add_subdirectory(bench)
endif()
if(SIEVEDEM_FUZZ)
  add_subdirectory(fuzz)
endif()
