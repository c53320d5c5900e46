# `brdf`, the estimation toolkit's command line (docs/cli.md).
add_executable(brdf
  main.cpp
  cmd_train.cpp
  cmd_info.cpp
  holdout_sets.cpp
)
target_link_libraries(brdf PRIVATE brdf_core CLI11::CLI11 spdlog::spdlog)
