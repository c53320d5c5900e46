# The scan job, its journal and requests, and (test_service) the service end to end.
add_executable(test_daemon
  test_scan_job.cpp
  test_qc_job.cpp
  test_journal.cpp
)
target_link_libraries(test_daemon PRIVATE gantry_daemon catch_main)
target_compile_definitions(test_daemon PRIVATE GANTRY_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                               GANTRY_DEFAULT_MODEL="${GANTRY_DEFAULT_MODEL}")
catch_discover_tests(test_daemon)
