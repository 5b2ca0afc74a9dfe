# Physics cases with known answers (label `verification`; long studies carry label `long`).
# Each case's test ends by checking the CSVs it wrote against the repository's convention
# ("name [unit]" headers, no comment lines; README, "Outputs"): SIEVEDEM_CSV_CHECK DIR NAME...
set(SIEVEDEM_CSV_CHECK ${PROJECT_SOURCE_DIR}/python/tests/csv_convention.py)
file(GLOB SIEVEDEM_VERIFICATION_CASES LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${SIEVEDEM_VERIFICATION_CASES})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
