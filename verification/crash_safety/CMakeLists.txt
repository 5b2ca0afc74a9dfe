# crash_safety: `sievedem shake` killed with SIGKILL at a random moment restarts from its last
# checkpoint bit for bit; SIGTERM and SIGINT stop it cleanly after writing a checkpoint; truncated
# and corrupted checkpoint and run files are refused naming the file (exit 1), never a crash.
add_test(NAME verification.crash_safety
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/crash_safety.sh $<TARGET_FILE:sievedem_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(verification.crash_safety PROPERTIES LABELS "verification;crash" TIMEOUT 300)
