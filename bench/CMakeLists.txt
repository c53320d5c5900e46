# Benchmarks: timing and memory targets are checked here, not in tests (docs/benchmarks.md).
add_executable(bench_decode bench_decode.cpp)
target_link_libraries(bench_decode PRIVATE brdf_core)
target_compile_definitions(bench_decode PRIVATE GANTRY_SHARED_DATA_DIR="${GANTRY_SHARED_DATA_DIR}")
add_executable(bench_estimation bench_estimation.cpp)
target_link_libraries(bench_estimation PRIVATE brdf_core)
target_compile_definitions(bench_estimation PRIVATE GANTRY_BUILD_DIR="${CMAKE_BINARY_DIR}")
