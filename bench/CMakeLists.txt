# Google Benchmark programs (partrans_bench) and the helpers bench/run_bench.py runs with
# them: partrans_memory (memory held by a large run) and partrans_bench_check (reference
# results the peer scripts in bench/peers/ are checked against).
add_executable(partrans_bench bench_advection.cpp bench_boundaries.cpp bench_diffusion.cpp bench_lines.cpp bench_peak.cpp bench_reconstruction.cpp bench_rows.cpp
                              bench_stream.cpp)
target_link_libraries(partrans_bench PRIVATE partrans_core partrans_build_flags benchmark::benchmark_main)

add_executable(partrans_memory memory.cpp)
target_link_libraries(partrans_memory PRIVATE partrans_core partrans_build_flags partrans_warnings)

add_executable(partrans_bench_check check.cpp)
target_link_libraries(partrans_bench_check PRIVATE partrans_core partrans_build_flags partrans_warnings)
