# gantryd: composes the core, the backends (sim/ and, later, drivers/) and the measurement pipeline.
add_library(gantry_daemon STATIC
  src/backends.cpp
  src/motion_controller.cpp
  src/measurement.cpp
  src/scanner.cpp
  src/truth_material.cpp
  src/plan_json.cpp
  src/dry_run.cpp
)
target_include_directories(gantry_daemon PUBLIC include)
target_link_libraries(gantry_daemon PUBLIC gantry_core gantry_sim brdf_files spdlog::spdlog)
target_compile_definitions(gantry_daemon PRIVATE GANTRY_DEFAULT_MODEL="${GANTRY_DEFAULT_MODEL}")

add_executable(gantryd src/main.cpp src/cmd_plan.cpp src/cmd_reachable.cpp src/cmd_dry_run.cpp)
target_link_libraries(gantryd PRIVATE gantry_daemon CLI11::CLI11)
