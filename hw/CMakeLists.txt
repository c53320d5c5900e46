# The hardware interfaces (axis, camera, light, clock, results and faults): the standard library only,
# so that sim/ and drivers/ sit beside each other on top of them and a driver links nothing else.
add_library(gantry_hw STATIC
  src/camera.cpp
  src/clock.cpp
  src/count_scale.cpp
  src/reconnect.cpp
)
target_include_directories(gantry_hw PUBLIC include)
