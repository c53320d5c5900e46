# `gantryctl`, the technician's command line over the service's HTTP API (docs/cli.md): main.cpp is
# the table of subcommands, one cmd_*.cpp each.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_executable(gantryctl main.cpp output.cpp api_client.cpp follow.cpp cmd_scan.cpp cmd_qc.cpp cmd_status.cpp cmd_requests.cpp
                         cmd_resume.cpp cmd_history.cpp cmd_fetch.cpp cmd_watch.cpp cmd_reference.cpp)
target_link_libraries(gantryctl PRIVATE brdf_core gantry_formats gantry_cli nlohmann_json::nlohmann_json PkgConfig::HTTPLIB)
