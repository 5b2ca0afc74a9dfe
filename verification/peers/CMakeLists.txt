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
