# Physics cases with known answers (label `verification`; long studies carry label `long`).
file(GLOB SIEVEDEM_VERIFICATION_CASES LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${SIEVEDEM_VERIFICATION_CASES})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
