# QC (core/qc): colour and gloss figures, their uncertainty, verdicts.
add_executable(test_qc test_qc.cpp)
target_link_libraries(test_qc PRIVATE brdf_qc catch_main)
catch_discover_tests(test_qc PROPERTIES ${GANTRY_SMALL_MODEL_TESTS})
target_compile_definitions(test_qc PRIVATE GANTRY_SHARED_DATA_DIR="${GANTRY_SHARED_DATA_DIR}")
