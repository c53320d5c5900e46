# Gantry kinematics, constraints, motion and scan planning: pure maths and config, on top of the
# reflectance core and the hardware interfaces' plain types (hw/). One file per geometry in
# src/geometries/, listed in the registry (src/geometry_registry.cpp).
add_library(gantry_core STATIC
  src/config.cpp
  src/geometry.cpp
  src/geometry_registry.cpp
  src/geometries/two_arm_spherical.cpp
  src/geometries/goniometer.cpp
  src/geometries/in_plane.cpp
  src/kinematics.cpp
  src/camera_model.cpp
  src/constraints.cpp
  src/motion.cpp
  src/pose_planner.cpp
  src/reachability.cpp
)
target_include_directories(gantry_core PUBLIC include PRIVATE src)
target_link_libraries(gantry_core PUBLIC brdf_core gantry_hw Eigen3::Eigen OpenMP::OpenMP_CXX)
