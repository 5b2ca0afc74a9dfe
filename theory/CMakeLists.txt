# Closed-form and reduced models (no DEM inside), built on GSL.
file(GLOB SIEVEDEM_THEORY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sievedem_theory ${SIEVEDEM_THEORY_SOURCES})
target_include_directories(sievedem_theory PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sievedem_theory PUBLIC GSL::gsl fmt::fmt)
target_compile_options(sievedem_theory PRIVATE -Wall -Wextra)
