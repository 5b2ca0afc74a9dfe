# libFuzzer targets (clang only; configure with -DSIEVEDEM_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++).
# scripts/ci-fuzz.sh builds and runs them; the library is instrumented by that build's flags
# (-fsanitize=fuzzer-no-link,address,undefined in CMAKE_CXX_FLAGS), the targets link libFuzzer's main.
#   fuzz_scene              parse_scene on arbitrary text (leading "#set k=v" lines are --set overrides)
#   fuzz_checkpoint         read_checkpoint on arbitrary bytes
#   fuzz_checkpoint_sealed  read_checkpoint on arbitrary HDF5 bytes given a valid integrity header, so
#                           that the HDF5 parser and the schema checks behind the checksum are reached
#   fuzz_run_file           read_run_measurements (compare's run-file reader) on arbitrary bytes
#   fuzz_packing            parse_packing (`shake --from` CSV) on arbitrary bytes
#   fuzz_sweep              parse_spec (sweep files) on arbitrary text, and expand on small accepted specs
#   fuzz_make_seeds         writes checkpoint and run-file seeds (a real run's, small synthetic ones) for the corpora
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SIEVEDEM_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
foreach(target fuzz_scene fuzz_checkpoint fuzz_checkpoint_sealed fuzz_run_file fuzz_packing fuzz_sweep)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE sievedem)
  target_compile_features(${target} PRIVATE cxx_std_17)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE sievedem)
target_compile_features(fuzz_make_seeds PRIVATE cxx_std_17)
target_compile_definitions(fuzz_make_seeds PRIVATE SIEVEDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
