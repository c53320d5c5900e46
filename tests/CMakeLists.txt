include(Catch)
# catch_discover_tests splits test names at ';': such a name becomes two ctest entries that run nothing.
file(GLOB_RECURSE gantry_test_sources ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source IN LISTS gantry_test_sources)
  file(STRINGS ${source} bad_names REGEX "TEST_CASE\\(\"[^\"]*;")
  if(bad_names)
    message(FATAL_ERROR "${source}: a TEST_CASE name contains ';', which ctest would split: ${bad_names}")
  endif()
endforeach()
# Catch2's main, compiled once (it is the slowest file of every test executable to compile).
add_library(catch_main STATIC catch_main.cpp)
target_link_libraries(catch_main PUBLIC Catch2::Catch2)
# support/: the helpers every test folder shares (scratch folders, the simulated gantry's config,
# the small model, child processes).
target_include_directories(catch_main PUBLIC support)

# The fixtures' files: models trained once per ctest run (FIXTURES_SETUP), for the tests that require them.
set(GANTRY_FIXTURE_DIR ${CMAKE_BINARY_DIR}/fixtures)
file(MAKE_DIRECTORY ${GANTRY_FIXTURE_DIR})
# The small analytic model of the reconstruction and QC tests (support/small_model.h).
add_executable(make_small_model support/make_small_model.cpp)
target_link_libraries(make_small_model PRIVATE brdf_core)
target_include_directories(make_small_model PRIVATE support)
target_compile_definitions(make_small_model PRIVATE GANTRY_SHARED_DATA_DIR="${GANTRY_SHARED_DATA_DIR}")
add_test(NAME fixture_small_model COMMAND make_small_model ${GANTRY_FIXTURE_DIR}/small.model)
set_tests_properties(fixture_small_model PROPERTIES FIXTURES_SETUP small_model COST 150)
# For catch_discover_tests(... PROPERTIES ${GANTRY_SMALL_MODEL_TESTS}) of the folders that use it.
set(GANTRY_SMALL_MODEL_TESTS FIXTURES_REQUIRED small_model ENVIRONMENT GANTRY_SMALL_MODEL=${GANTRY_FIXTURE_DIR}/small.model)

# One folder per library.
add_subdirectory(base)
add_subdirectory(brdf)
add_subdirectory(qc)
add_subdirectory(gantry)
add_subdirectory(sim)
add_subdirectory(daemon)
add_subdirectory(drivers)
add_subdirectory(fuzz)
add_subdirectory(tools)

# The shape of the tree (tests/layout): each folder includes only its own library and the ones below it.
add_test(NAME layers COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layout/test_layers.py ${CMAKE_SOURCE_DIR})
# No function in product code over 80 lines, generated code aside.
add_test(NAME function_length COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layout/test_function_length.py ${CMAKE_SOURCE_DIR})

# Command-line contract.
add_test(NAME brdf_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_brdf_cli.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
add_test(NAME gantryd_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_gantryd_cli.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_SOURCE_DIR})
# Its `gantryd check` of config/sim-protocols.json serves a GigE Vision camera on 127.0.0.1:3956.
set_tests_properties(gantryd_cli PROPERTIES RESOURCE_LOCK gige)
# Hostile files: outputs at inputs or devices, a full disk, FIFOs, reused run folders.
add_test(NAME hostile_files COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_hostile_files.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
                                        ${CMAKE_SOURCE_DIR})

# The shared 90-material MERL model (paper's hold-out), trained once through the CLI.
add_test(NAME fixture_merl90_train
         COMMAND brdf train --materials ${GANTRY_SHARED_DATA_DIR}/nbrdf/merl --holdout paper10
                 --split soft-specular --out ${GANTRY_FIXTURE_DIR}/merl90.model)
# Started first (COST: ctest runs the costliest first): three tests wait for it.
set_tests_properties(fixture_merl90_train PROPERTIES FIXTURES_SETUP merl90 COST 200)

add_executable(test_merl90 merl/test_merl90.cpp)
target_link_libraries(test_merl90 PRIVATE brdf_core catch_main)
target_compile_definitions(test_merl90 PRIVATE GANTRY_FIXTURE_DIR="${GANTRY_FIXTURE_DIR}"
                                               GANTRY_SHARED_DATA_DIR="${GANTRY_SHARED_DATA_DIR}")
add_test(NAME merl90 COMMAND test_merl90)
set_tests_properties(merl90 PROPERTIES FIXTURES_REQUIRED merl90)

# End-to-end dry runs with MERL materials on the 90-material model.
add_executable(test_dry_run merl/test_dry_run.cpp)
target_link_libraries(test_dry_run PRIVATE gantry_daemon catch_main)
target_compile_definitions(test_dry_run PRIVATE GANTRY_FIXTURE_DIR="${GANTRY_FIXTURE_DIR}"
                                                GANTRY_SHARED_DATA_DIR="${GANTRY_SHARED_DATA_DIR}"
                                                GANTRY_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME dry_run COMMAND test_dry_run)
set_tests_properties(dry_run PROPERTIES FIXTURES_REQUIRED merl90)

# The dry run with every device behind a real protocol, against the in-process simulation.
add_executable(test_dry_run_protocols merl/test_dry_run_protocols.cpp)
target_link_libraries(test_dry_run_protocols PRIVATE gantry_daemon catch_main)
target_compile_definitions(test_dry_run_protocols PRIVATE GANTRY_FIXTURE_DIR="${GANTRY_FIXTURE_DIR}"
                                                          GANTRY_SHARED_DATA_DIR="${GANTRY_SHARED_DATA_DIR}"
                                                          GANTRY_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME dry_run_protocols COMMAND test_dry_run_protocols)
set_tests_properties(dry_run_protocols PROPERTIES FIXTURES_REQUIRED merl90 LABELS loopback RESOURCE_LOCK gige)

# The service's tests, each a Python script of tests/service/ run on the built binaries, the source,
# the built-in model and the measured materials, against daemons on 127.0.0.1.
function(gantry_service_test name script timeout)
  add_test(NAME ${name} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/service/${script}
                                ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_SOURCE_DIR} ${GANTRY_DEFAULT_MODEL}
                                ${GANTRY_SHARED_DATA_DIR}/nbrdf/merl)
  set_tests_properties(${name} PROPERTIES LABELS loopback TIMEOUT ${timeout} ${ARGN})
endfunction()
# gantryd as a service, end to end over HTTP on 127.0.0.1 and through gantryctl: scans, pause, abort,
# e-stop in a move, kill -9 and resume, SIGTERM, bad requests, the bearer token.
gantry_service_test(service test_service.py 900)
# The service attacked over raw sockets: bytes that are not UTF-8, many streams and slow or idle
# connections against the e-stop, two daemons on one gantry or port, chunked and pipelined requests.
gantry_service_test(service_attack test_attack.py 900)
# gantryctl as a technician meets it: addresses, near-miss names, sentences, a queue held by the e-stop,
# Ctrl-C while following, `gantryctl watch`, the bar on a 60-column pseudo-terminal.
gantry_service_test(service_client test_client.py 900)
# The web console in Debian's chromium (headless, through chromium-driver and python3-selenium): each
# page against a running service, a scan followed to its end, a QC job's verdict, the e-stop button.
gantry_service_test(service_console test_console.py 900)
# gantryd's log under systemd against a journal socket of its own (a private mount namespace, as root;
# skipped, never passed, without one).
gantry_service_test(service_journal test_journal.py 600 SKIP_RETURN_CODE 77)
# Under the sanitizers everything runs about ten times slower: the tests that wait on real time scale
# their waits by GANTRY_TEST_TIME_SCALE.
if(GANTRY_SANITIZE)
  set_tests_properties(service service_attack service_client service_console PROPERTIES TIMEOUT 9000 ENVIRONMENT GANTRY_TEST_TIME_SCALE=10)
  set_tests_properties(dry_run_protocols PROPERTIES ENVIRONMENT GANTRY_TEST_TIME_SCALE=10)
endif()
# The longest tests start first (a fresh build has no timings of its own: ctest orders by COST), so that
# the run does not end on one of them with a core idle. Their seconds in the dev build, 2026-12-24.
foreach(entry IN ITEMS service:94 gantryd_cli:79 service_attack:63 brdf_cli:42 dry_run_protocols:33 hostile_files:25
                       dry_run:23 service_console:21 service_client:21 merl90:19)
  string(REPLACE ":" ";" entry ${entry})
  list(GET entry 0 test_name)
  list(GET entry 1 test_cost)
  set_tests_properties(${test_name} PROPERTIES COST ${test_cost})
endforeach()
