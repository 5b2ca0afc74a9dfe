# peers: sievedem's peer-compatible laws (hooke/history, Hertz-Mindlin with Tsuji damping) against
# LAMMPS and closed forms (two-sphere impacts; Chung & Ooi 2011 tests 1-4). Needs LAMMPS
# (run_peers.sh installs Debian's package when missing): label `long`, not in CI.
add_executable(sievedem_peer_case peer_case.cpp)
target_link_libraries(sievedem_peer_case PRIVATE sievedem)
target_compile_options(sievedem_peer_case PRIVATE -Wall -Wextra)
set_target_properties(sievedem_peer_case PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_test(NAME long.peers
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_peers.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/out)
set_tests_properties(long.peers PROPERTIES LABELS long TIMEOUT 3600)

# The sieving rate q of the thesis's default case (611 spheres, S2 = 0.0108 m, Gamma = 30) with
# hooke/history in both codes over 8 poured packings (sieving_rate.py; ~5 min on one core).
# Then its CSV against the convention.
add_test(NAME long.peers_sieving
         COMMAND sh -c "/usr/bin/python3 \"$1\" --sievedem \"$2\" --out \"$3\" && /usr/bin/python3 \"$4\" \"$3/sieving_rate.csv\""
                 sh ${CMAKE_CURRENT_SOURCE_DIR}/sieving_rate.py $<TARGET_FILE:sievedem_cli>
                 ${CMAKE_CURRENT_BINARY_DIR}/out/sieving-rate ${SIEVEDEM_CSV_CHECK})
set_tests_properties(long.peers_sieving PROPERTIES LABELS long TIMEOUT 3600)
# Its pure-Python parts: the q fit against hand-worked series and the C++ fit's own cases, the Welch
# and paired tests against hand-worked values, the LAMMPS hold-up count (numpy, scipy, pytest).
add_test(NAME python.peers_sieving
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
set_tests_properties(python.peers_sieving PROPERTIES LABELS "unit;script" TIMEOUT 300)
