# The command-line tools' shared main() and option checks (CLI11), used by brdf and gantryd.
add_library(gantry_cli INTERFACE)
target_include_directories(gantry_cli INTERFACE include)
target_link_libraries(gantry_cli INTERFACE CLI11::CLI11 spdlog::spdlog gantry_base)
