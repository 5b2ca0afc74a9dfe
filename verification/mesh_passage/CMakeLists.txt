# mesh_passage: the probability of a clean vertical passage through the still bump mesh, derived,
# checked by geometric Monte Carlo and by DEM drops, plotted (README.md here).
add_executable(verify_mesh_passage mesh_passage.cpp)
target_link_libraries(verify_mesh_passage PRIVATE sievedem)
target_compile_options(verify_mesh_passage PRIVATE -Wall -Wextra)

set(MESH_PASSAGE_PYTHON /usr/bin/python3)
set(MESH_PASSAGE_PLOT ${CMAKE_CURRENT_SOURCE_DIR}/plot_mesh_passage.py)
add_test(NAME verification.mesh_passage
         COMMAND sh -c "\"$1\" --out \"$2\" && \"$3\" \"$4\" \"$2\" && \"$3\" \"$5\" \"$2\" mesh_passage.csv"
                 sh $<TARGET_FILE:verify_mesh_passage> ${CMAKE_CURRENT_BINARY_DIR} ${MESH_PASSAGE_PYTHON} ${MESH_PASSAGE_PLOT} ${SIEVEDEM_CSV_CHECK})
set_tests_properties(verification.mesh_passage PROPERTIES LABELS verification TIMEOUT 600)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/long)
add_test(NAME long.mesh_passage
         COMMAND sh -c "\"$1\" --full --out \"$2\" && \"$3\" \"$4\" \"$2\" && \"$3\" \"$5\" \"$2\" mesh_passage.csv"
                 sh $<TARGET_FILE:verify_mesh_passage> ${CMAKE_CURRENT_BINARY_DIR}/long ${MESH_PASSAGE_PYTHON} ${MESH_PASSAGE_PLOT} ${SIEVEDEM_CSV_CHECK})
set_tests_properties(long.mesh_passage PROPERTIES LABELS long TIMEOUT 3600)
