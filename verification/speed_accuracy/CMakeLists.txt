# speed_accuracy: error against cost for both fixed-step schemes and CVODE Adams/BDF with and
# without events on four cases. The reduced sweep is a verification test; the full one is long.
add_executable(verify_speed_accuracy speed_accuracy.cpp)
target_link_libraries(verify_speed_accuracy PRIVATE sievedem)
target_compile_options(verify_speed_accuracy PRIVATE -Wall -Wextra)

set(SPEED_ACCURACY_PLOT ${CMAKE_CURRENT_SOURCE_DIR}/plot_speed_accuracy.py)
add_test(NAME verification.speed_accuracy
         COMMAND sh -c "\"$1\" --out \"$2\" && \"$3\" \"$4\" \"$2\" && \"$3\" \"$5\" \"$2\" speed_accuracy.csv crossovers.csv"
                 sh $<TARGET_FILE:verify_speed_accuracy> ${CMAKE_CURRENT_BINARY_DIR} /usr/bin/python3 ${SPEED_ACCURACY_PLOT} ${SIEVEDEM_CSV_CHECK})
set_tests_properties(verification.speed_accuracy PROPERTIES LABELS verification TIMEOUT 300)

file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/long)
add_test(NAME long.speed_accuracy
         COMMAND sh -c "\"$1\" --full --out \"$2\" && \"$3\" \"$4\" \"$2\" && \"$3\" \"$5\" \"$2\" speed_accuracy.csv crossovers.csv"
                 sh $<TARGET_FILE:verify_speed_accuracy> ${CMAKE_CURRENT_BINARY_DIR}/long /usr/bin/python3 ${SPEED_ACCURACY_PLOT} ${SIEVEDEM_CSV_CHECK})
set_tests_properties(long.speed_accuracy PROPERTIES LABELS long TIMEOUT 7200)

add_test(NAME verification.speed_accuracy_crossovers
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_crossovers.py)
set_tests_properties(verification.speed_accuracy_crossovers PROPERTIES LABELS verification)
