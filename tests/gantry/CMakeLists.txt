# The gantry library (core/gantry): config, kinematics, constraints and planning.
add_executable(test_gantry
  test_config.cpp
  test_kinematics.cpp
  test_planner.cpp
)
target_link_libraries(test_gantry PRIVATE gantry_core catch_main)
target_compile_definitions(test_gantry PRIVATE GANTRY_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
catch_discover_tests(test_gantry)
