# Benchmarks (configure with -DSIEVEDEM_BENCH=ON): Google Benchmark kernels of the force and
# neighbour loops, and the sievedem side of the whole-run comparison with LAMMPS (bench/vs-lammps).
find_package(benchmark REQUIRED)

add_executable(sievedem_bench_kernels kernels_bench.cpp)
target_link_libraries(sievedem_bench_kernels PRIVATE sievedem benchmark::benchmark)
target_compile_options(sievedem_bench_kernels PRIVATE -Wall -Wextra)
target_compile_definitions(sievedem_bench_kernels PRIVATE SIEVEDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(sievedem_bench_run run_bed.cpp)
target_link_libraries(sievedem_bench_run PRIVATE sievedem)
target_compile_options(sievedem_bench_run PRIVATE -Wall -Wextra)
set_target_properties(sievedem_bench_run sievedem_bench_kernels PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
