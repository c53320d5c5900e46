# The daemon (daemon/): the scanner on the simulated gantry, the scan job, its journal and requests, the files of a scan folder read back, the history, and (test_service) the service end to end.
add_executable(test_daemon
  test_scan.cpp
  test_scan_job.cpp
  test_qc_job.cpp
  test_journal.cpp
  test_scan_folder.cpp
  test_history.cpp
  test_plan_cache.cpp
  test_scan_reading.cpp
  test_qc_report.cpp
)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)  # test_history edits a database as a user could
target_link_libraries(test_daemon PRIVATE gantry_daemon catch_main PkgConfig::SQLITE3)
target_compile_definitions(test_daemon PRIVATE GANTRY_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                               GANTRY_DEFAULT_MODEL="${GANTRY_DEFAULT_MODEL}")
catch_discover_tests(test_daemon)
