# sphere_wall: sphere on a plane wall (head-on e, oblique gross sliding) and the no-energy-gain sweep
# over impact angle and μ for sphere–wall and sphere–sphere impacts.
add_executable(verify_sphere_wall sphere_wall.cpp)
target_link_libraries(verify_sphere_wall PRIVATE sievedem)
target_compile_options(verify_sphere_wall PRIVATE -Wall -Wextra)

set(SPHERE_WALL_PYTHON /usr/bin/python3)
set(SPHERE_WALL_PLOT ${CMAKE_CURRENT_SOURCE_DIR}/plot_sphere_wall.py)
add_test(NAME verification.sphere_wall
         COMMAND sh -c "\"$1\" --out \"$2\" && \"$3\" \"$4\" \"$2\" && \"$3\" \"$5\" \"$2\" sphere_wall_headon.csv sphere_wall_oblique.csv sphere_wall.csv"
                 sh $<TARGET_FILE:verify_sphere_wall> ${CMAKE_CURRENT_BINARY_DIR} ${SPHERE_WALL_PYTHON} ${SPHERE_WALL_PLOT} ${SIEVEDEM_CSV_CHECK})
set_tests_properties(verification.sphere_wall PROPERTIES LABELS verification TIMEOUT 300)

file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/long)
add_test(NAME long.sphere_wall
         COMMAND sh -c "\"$1\" --long --out \"$2\" && \"$3\" \"$4\" \"$2\" && \"$3\" \"$5\" \"$2\" sphere_wall_headon.csv sphere_wall_oblique.csv sphere_wall.csv"
                 sh $<TARGET_FILE:verify_sphere_wall> ${CMAKE_CURRENT_BINARY_DIR}/long ${SPHERE_WALL_PYTHON} ${SPHERE_WALL_PLOT} ${SIEVEDEM_CSV_CHECK})
set_tests_properties(long.sphere_wall PROPERTIES LABELS long TIMEOUT 3600)
