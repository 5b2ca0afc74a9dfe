# two_sphere: head-on Walton collisions (restitution, contact time, thesis reset, energy) vs n.
add_executable(verify_two_sphere two_sphere.cpp)
target_link_libraries(verify_two_sphere PRIVATE sievedem)
target_compile_options(verify_two_sphere PRIVATE -Wall -Wextra)

set(TWO_SPHERE_PYTHON /usr/bin/python3)
set(TWO_SPHERE_PLOT ${CMAKE_CURRENT_SOURCE_DIR}/plot_two_sphere.py)
add_test(NAME verification.two_sphere
         COMMAND sh -c "\"$1\" --out \"$2\" && \"$3\" \"$4\" \"$2\" && \"$3\" \"$5\" \"$2\" two_sphere.csv two_sphere_orders.csv"
                 sh $<TARGET_FILE:verify_two_sphere> ${CMAKE_CURRENT_BINARY_DIR} ${TWO_SPHERE_PYTHON} ${TWO_SPHERE_PLOT} ${SIEVEDEM_CSV_CHECK})
set_tests_properties(verification.two_sphere PROPERTIES LABELS verification TIMEOUT 300)

file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/long)
add_test(NAME long.two_sphere
         COMMAND sh -c "\"$1\" --long --out \"$2\" && \"$3\" \"$4\" \"$2\" && \"$3\" \"$5\" \"$2\" two_sphere.csv two_sphere_orders.csv"
                 sh $<TARGET_FILE:verify_two_sphere> ${CMAKE_CURRENT_BINARY_DIR}/long ${TWO_SPHERE_PYTHON} ${TWO_SPHERE_PLOT} ${SIEVEDEM_CSV_CHECK})
set_tests_properties(long.two_sphere PROPERTIES LABELS long TIMEOUT 3600)
