# `gantryctl`, the technician's command line over the service's HTTP API (docs/cli.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_executable(gantryctl main.cpp api_client.cpp follow.cpp)
target_link_libraries(gantryctl PRIVATE brdf_core gantry_formats gantry_cli nlohmann_json::nlohmann_json PkgConfig::HTTPLIB)
