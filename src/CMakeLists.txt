# The simulator: library `sievedem` (every folder but cli/) and the `sievedem` command.
# Folders bottom to top; a folder includes only folders before it in this list. A folder's
# subfolders (integrate/cvode/) are part of it.
set(SIEVEDEM_LAYERS core contact boundary neighbor model forces integrate run diagnose scene io procedure
    study analysis)
set(SIEVEDEM_SOURCES)
foreach(layer ${SIEVEDEM_LAYERS})
  file(GLOB layer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*/*.cpp)
  list(APPEND SIEVEDEM_SOURCES ${layer_sources})
endforeach()
add_library(sievedem ${SIEVEDEM_SOURCES})
target_include_directories(sievedem PUBLIC ${PROJECT_SOURCE_DIR}/src ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(sievedem PUBLIC
  Eigen3::Eigen sievedem_theory
  SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
  ${HDF5_C_LIBRARIES} toml11::toml11 fmt::fmt nlohmann_json::nlohmann_json)
target_compile_options(sievedem PRIVATE -Wall -Wextra)
# 3-vectors (contacts, positions) as plain scalar code: Eigen's packets of 2 + 1 for them spend
# more instructions on shuffles than they save (measured on the force loop with callgrind).
target_compile_definitions(sievedem PUBLIC EIGEN_UNALIGNED_VECTORIZE=0)
target_compile_definitions(sievedem PRIVATE SIEVEDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(SIEVEDEM_OPENMP AND OpenMP_CXX_FOUND)
  target_link_libraries(sievedem PUBLIC OpenMP::OpenMP_CXX)
  target_compile_definitions(sievedem PUBLIC SIEVEDEM_HAVE_OPENMP=1)
endif()

file(GLOB SIEVEDEM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(sievedem_cli ${SIEVEDEM_CLI_SOURCES})
set_target_properties(sievedem_cli PROPERTIES OUTPUT_NAME sievedem RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(sievedem_cli PRIVATE sievedem CLI11::CLI11)
target_compile_options(sievedem_cli PRIVATE -Wall -Wextra)
target_compile_definitions(sievedem_cli PRIVATE SIEVEDEM_VERSION="${PROJECT_VERSION}")

# Optional OpenMPI for `sievedem sweep` across ranks (mpirun -np K sievedem sweep ...).
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_link_libraries(sievedem_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(sievedem_cli PRIVATE SIEVEDEM_HAVE_MPI=1)
endif()

# io/build_info.hpp (version, git commit, build type, compiler, target for the outputs' provenance), made at
# configure time and brought up to date at every build (cmake/build_info.cmake).
set(SIEVEDEM_BUILD_INFO_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(SIEVEDEM_BUILD_INFO_ARGS -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${SIEVEDEM_BUILD_INFO_DIR}/io/build_info.hpp
    -DVERSION=${PROJECT_VERSION} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}" "-DTARGET=${SIEVEDEM_TARGET}")
execute_process(COMMAND ${CMAKE_COMMAND} ${SIEVEDEM_BUILD_INFO_ARGS} -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake)
add_custom_target(sievedem_build_info
  COMMAND ${CMAKE_COMMAND} ${SIEVEDEM_BUILD_INFO_ARGS} -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${SIEVEDEM_BUILD_INFO_DIR}/io/build_info.hpp
  COMMENT "provenance: git describe"
  VERBATIM)
add_dependencies(sievedem sievedem_build_info)
target_include_directories(sievedem PRIVATE ${SIEVEDEM_BUILD_INFO_DIR})
