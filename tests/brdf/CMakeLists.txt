# The reflectance core (core/brdf and core/base): coordinates, grids, files, the model, training,
# reconstruction and its stability.
add_executable(test_brdf
  test_rusinkiewicz.cpp
  test_merl_grid.cpp
  test_merl_binary.cpp
  test_nbrdf.cpp
  test_analytic.cpp
  test_median_pca.cpp
  test_training.cpp
  test_reconstruction.cpp
  test_stability.cpp
  test_robust_settings.cpp
  test_kernel_prior.cpp
  test_replay_border.cpp
  test_asserts.cpp
)
target_link_libraries(test_brdf PRIVATE brdf_core catch_main nlohmann_json::nlohmann_json)
target_compile_definitions(test_brdf PRIVATE GANTRY_SHARED_DATA_DIR="${GANTRY_SHARED_DATA_DIR}")
catch_discover_tests(test_brdf PROPERTIES ${GANTRY_SMALL_MODEL_TESTS})
