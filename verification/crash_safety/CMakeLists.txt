# crash_safety: `sievedem shake` killed with SIGKILL at a random moment restarts from its last
# checkpoint bit for bit (every output: run.h5's datasets, series.csv, final.csv, the long-term
# profiles); SIGTERM and SIGINT, between two output rows too, stop it cleanly after writing a
# checkpoint; truncated and corrupted checkpoint and run files are refused naming the file (exit 1),
# never a crash. crash_safety.long: the same with 100 SIGKILLs (CRASH_KILLS=100).
add_executable(sievedem_h5_digest h5_digest.cpp)
target_link_libraries(sievedem_h5_digest PRIVATE sievedem)
target_compile_features(sievedem_h5_digest PRIVATE cxx_std_17)
add_test(NAME verification.crash_safety
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/crash_safety.sh $<TARGET_FILE:sievedem_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/work $<TARGET_FILE:sievedem_h5_digest>)
set_tests_properties(verification.crash_safety PROPERTIES LABELS "verification;crash" TIMEOUT 300)
add_test(NAME verification.crash_safety.long
         COMMAND ${CMAKE_COMMAND} -E env CRASH_KILLS=100
                 bash ${CMAKE_CURRENT_SOURCE_DIR}/crash_safety.sh $<TARGET_FILE:sievedem_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/work-long $<TARGET_FILE:sievedem_h5_digest>)
set_tests_properties(verification.crash_safety.long PROPERTIES LABELS "verification;crash;long" TIMEOUT 3600)
