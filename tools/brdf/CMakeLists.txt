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
  holdout_sets.cpp
  dirs_file.cpp
  direction_source.cpp
  eval_runner.cpp
)
target_link_libraries(brdf PRIVATE brdf_core CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
