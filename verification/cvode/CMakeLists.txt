# cvode: the CVODE integrator against exact head-on answers (with derived bounds), the fixed-step
# limit of oblique frictional impacts, gross sliding, and a sphere resting on or dropped onto a plane.
add_executable(verify_cvode cvode_cases.cpp)
target_link_libraries(verify_cvode PRIVATE sievedem)
target_compile_options(verify_cvode PRIVATE -Wall -Wextra)

add_test(NAME verification.cvode
         COMMAND sh -c "\"$1\" --out \"$2\" && \"$3\" \"$4\" \"$2\" && \"$3\" \"$5\" \"$2\" head_on.csv oblique.csv gross_sliding.csv rest_drop.csv rest_drop_series.csv"
                 sh $<TARGET_FILE:verify_cvode> ${CMAKE_CURRENT_BINARY_DIR} /usr/bin/python3
                 ${CMAKE_CURRENT_SOURCE_DIR}/plot_cvode.py ${SIEVEDEM_CSV_CHECK})
set_tests_properties(verification.cvode PROPERTIES LABELS verification TIMEOUT 300)
