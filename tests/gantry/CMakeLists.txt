add_executable(test_gantry
  ../core/main.cpp
  test_config.cpp
  test_kinematics.cpp
  test_planner.cpp
  test_sim.cpp
  test_scan.cpp
)
target_link_libraries(test_gantry PRIVATE gantry_daemon Catch2::Catch2)
target_compile_definitions(test_gantry PRIVATE GANTRY_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
catch_discover_tests(test_gantry)
