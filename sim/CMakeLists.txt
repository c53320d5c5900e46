# The simulated gantry: a backend like any other (chosen by "type": "sim" in the config), used by
# dry runs, tests and CI.
add_library(gantry_sim STATIC
  src/world.cpp
  src/faults.cpp
  src/sim_axis.cpp
  src/sim_camera.cpp
  src/sim_light.cpp
)
target_include_directories(gantry_sim PUBLIC include)
target_link_libraries(gantry_sim PUBLIC gantry_core)

add_subdirectory(peers)
