# extremes: single impacts at the edges of the parameter space (K1, e, μ, angle, size ratio, wall)
# under every integrator from its loosest accepted setting to a tight one: each run is correct
# within its derived bound, refused at read time, or stopped with a remedy; never wrong, never hung.
add_executable(verify_extremes extremes.cpp)
target_link_libraries(verify_extremes PRIVATE sievedem)
target_compile_options(verify_extremes PRIVATE -Wall -Wextra)

set(EXTREMES_PYTHON /usr/bin/python3)
set(EXTREMES_PLOT ${CMAKE_CURRENT_SOURCE_DIR}/plot_extremes.py)
add_test(NAME verification.extremes
         COMMAND sh -c "\"$1\" --out \"$2\" && \"$3\" \"$4\" \"$2\" && \"$3\" \"$5\" \"$2\" extremes.csv"
                 sh $<TARGET_FILE:verify_extremes> ${CMAKE_CURRENT_BINARY_DIR} ${EXTREMES_PYTHON} ${EXTREMES_PLOT} ${SIEVEDEM_CSV_CHECK})
set_tests_properties(verification.extremes PROPERTIES LABELS verification TIMEOUT 300)

file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/full)
add_test(NAME long.extremes
         COMMAND sh -c "\"$1\" --full --out \"$2\" && \"$3\" \"$4\" \"$2\" && \"$3\" \"$5\" \"$2\" extremes.csv"
                 sh $<TARGET_FILE:verify_extremes> ${CMAKE_CURRENT_BINARY_DIR}/full ${EXTREMES_PYTHON} ${EXTREMES_PLOT} ${SIEVEDEM_CSV_CHECK})
set_tests_properties(long.extremes PROPERTIES LABELS long TIMEOUT 7200)
