# The toolkit's file formats and direction sets (DIRS.json, SAMPLES.json, MASK.bin, named sets), shared
# with gantryd.
add_library(brdf_files STATIC holdout_sets.cpp dirs_file.cpp direction_source.cpp)
target_include_directories(brdf_files PUBLIC .)
target_link_libraries(brdf_files PUBLIC brdf_core nlohmann_json::nlohmann_json)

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
)
target_link_libraries(brdf PRIVATE brdf_files brdf_core CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
