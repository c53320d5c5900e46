# The simulated gantry (sim/): axes, camera, light, physics and faults, through the backend table.
add_executable(test_sim test_sim.cpp)
target_link_libraries(test_sim PRIVATE gantry_daemon catch_main)
target_compile_definitions(test_sim PRIVATE GANTRY_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
catch_discover_tests(test_sim)
