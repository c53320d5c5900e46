# Benchmarks: timing and memory targets are checked here, not in tests (docs/benchmarks.md).
add_executable(bench_decode bench_decode.cpp)
target_link_libraries(bench_decode PRIVATE brdf_core)
target_compile_definitions(bench_decode PRIVATE GANTRY_SHARED_DATA_DIR="${GANTRY_SHARED_DATA_DIR}")
