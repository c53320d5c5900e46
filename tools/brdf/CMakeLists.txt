# `brdf`, the estimation toolkit's command line (docs/cli.md).
add_executable(brdf
  main.cpp
  cmd_train.cpp
  cmd_info.cpp
  cmd_directions.cpp
  cmd_reconstruct.cpp
  cmd_eval.cpp
  cmd_render.cpp
  cmd_stress.cpp
  cmd_crossval.cpp
  cmd_report.cpp
  eval_runner.cpp
  test_materials.cpp
)
target_link_libraries(brdf PRIVATE brdf_core gantry_cli nlohmann_json::nlohmann_json)
