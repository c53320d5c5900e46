# gantryd: four parts, one folder each, each folder its include prefix (gantryd/<part>/).
#   formats/   the daemon's own files (scan requests, journal lines, PLAN.json, the scan folder's files
#              read back, tokens) on the core alone: the fuzz build links them without the backends
#   engine/    the acquisition: backends table, motion, measurement, scanner, planning, the scan job in
#              phases, QC jobs, dry runs, budgets, device checks, the owner lock
#   service/   the long-running service: queue, history, events, HTTP server and API
#   commands/  gantryd's subcommands, one file each, on cli::run_tool
add_library(gantry_formats STATIC
  formats/src/scan_request.cpp
  formats/src/journal.cpp
  formats/src/plan_json.cpp
  formats/src/scan_folder.cpp
  formats/src/token_file.cpp
  formats/src/scan_state.cpp
  formats/src/plan_cache_file.cpp
  formats/src/budget_table.cpp
)
target_include_directories(gantry_formats PUBLIC formats/include)
target_link_libraries(gantry_formats PUBLIC gantry_core brdf_qc)
if(GANTRY_FUZZ)
  return()
endif()

add_library(gantry_engine STATIC
  engine/src/backends.cpp
  engine/src/backends/sim.cpp
  engine/src/backends/modbus.cpp
  engine/src/backends/grbl.cpp
  engine/src/backends/serial_light.cpp
  engine/src/backends/aravis.cpp
  engine/src/motion_controller.cpp
  engine/src/measurement.cpp
  engine/src/scanner.cpp
  engine/src/scan_plan.cpp
  engine/src/plan_cache.cpp
  engine/src/stage_timer.cpp
  engine/src/truth_material.cpp
  engine/src/job_control.cpp
  engine/src/scan_job.cpp
  engine/src/scan_session.cpp
  engine/src/scan_files.cpp
  engine/src/qc_job.cpp
  engine/src/qc_report.cpp
  engine/src/dry_run.cpp
  engine/src/owner_lock.cpp
  engine/src/plot.cpp
  engine/src/scan_budget.cpp
  engine/src/scan_reading.cpp
  engine/src/device_check.cpp
)
target_include_directories(gantry_engine PUBLIC engine/include)
target_link_libraries(gantry_engine PUBLIC gantry_formats gantry_core brdf_qc gantry_sim gantry_sim_peers gantry_driver_config
                      spdlog::spdlog)
target_compile_definitions(gantry_engine PRIVATE GANTRY_DEFAULT_MODEL="${GANTRY_DEFAULT_MODEL}")

find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(MHD REQUIRED IMPORTED_TARGET libmicrohttpd)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
set(GANTRY_CONSOLE_FILES index.html console.js console.css)
list(TRANSFORM GANTRY_CONSOLE_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/service/console/ OUTPUT_VARIABLE GANTRY_CONSOLE_SOURCES)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/console_files.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/console_files.cpp -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/service/console
          "-DFILES=${GANTRY_CONSOLE_FILES}" -P ${CMAKE_CURRENT_SOURCE_DIR}/service/console/embed.cmake
  DEPENDS ${GANTRY_CONSOLE_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/service/console/embed.cmake
  COMMENT "Embedding the web console"
  VERBATIM)
add_library(gantry_service STATIC
  ${CMAKE_CURRENT_BINARY_DIR}/console_files.cpp
  service/src/event_bus.cpp
  service/src/history.cpp
  service/src/service.cpp
  service/src/http_server.cpp
  service/src/http_api.cpp
)
target_include_directories(gantry_service PUBLIC service/include)
target_link_libraries(gantry_service PUBLIC gantry_engine PRIVATE PkgConfig::SQLITE3 PkgConfig::MHD)

# gantry_daemon: the whole daemon as a library (tests and gantryd link it).
add_library(gantry_daemon INTERFACE)
target_link_libraries(gantry_daemon INTERFACE gantry_service gantry_engine gantry_formats)

add_executable(gantryd commands/main.cpp commands/cmd_plan.cpp commands/cmd_reachable.cpp commands/cmd_dry_run.cpp
               commands/cmd_check.cpp commands/cmd_serve.cpp commands/cmd_soak.cpp commands/cmd_budget.cpp
               commands/cmd_qc_study.cpp commands/plan_cache_options.cpp commands/journal_logger.cpp)
target_link_libraries(gantryd PRIVATE gantry_daemon gantry_cli PkgConfig::SYSTEMD PkgConfig::HTTPLIB)
