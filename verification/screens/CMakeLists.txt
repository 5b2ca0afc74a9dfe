# screens: near-mesh kinetics (issue 18 item 4), README.md here.
#   verification.screens (label verification, < 1 min): the study's machinery, reduced (R = 2, short runs).
#   python.screens_stats (label unit): near_stats.py against hand-worked values.
#   long.screens_near_mesh (label long, ~10 min on 2 cores): the full study into the build folder.
set(SCREENS_PYTHON /usr/bin/python3)
set(SCREENS_DIR ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME verification.screens
         COMMAND ${SCREENS_PYTHON} ${SCREENS_DIR}/check_ci.py $<TARGET_FILE:sievedem_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/ci)
set_tests_properties(verification.screens PROPERTIES LABELS verification TIMEOUT 180)
add_test(NAME python.screens_stats
         COMMAND ${SCREENS_PYTHON} -m pytest -q -p no:cacheprovider ${SCREENS_DIR}/tests)
set_tests_properties(python.screens_stats PROPERTIES LABELS "unit;script" TIMEOUT 120)
add_test(NAME long.screens_near_mesh
         COMMAND ${SCREENS_PYTHON} ${SCREENS_DIR}/run_study.py --full --sievedem $<TARGET_FILE:sievedem_cli>
                 -o ${CMAKE_CURRENT_BINARY_DIR}/full)
set_tests_properties(long.screens_near_mesh PROPERTIES LABELS long TIMEOUT 7200)
# verification.inclined (label verification, ~10 s): the inclined-screen sweep reduced to 0.4 s runs,
# inclined.py on it, the mass balance and the geometric zero of the oversize class.
add_test(NAME verification.inclined
         COMMAND ${SCREENS_PYTHON} ${SCREENS_DIR}/check_inclined.py $<TARGET_FILE:sievedem_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/inclined)
set_tests_properties(verification.inclined PROPERTIES LABELS verification TIMEOUT 180)
# long.screens_report (label long, ~10 min on 2 cores): the whole report (make_screens_report.py, README.md
# here) into the build folder; the pytest of python.screens_stats checks its refusals (mixed builds, run lengths).
add_test(NAME long.screens_report
         COMMAND ${SCREENS_PYTHON} ${SCREENS_DIR}/make_screens_report.py --build ${PROJECT_BINARY_DIR}
                 -o ${CMAKE_CURRENT_BINARY_DIR}/report)
set_tests_properties(long.screens_report PROPERTIES LABELS long TIMEOUT 7200)
