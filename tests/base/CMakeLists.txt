# The base library (core/base): typed readers, input and output files, checksums, units.
add_executable(test_base test_base.cpp)
target_link_libraries(test_base PRIVATE gantry_base catch_main)
catch_discover_tests(test_base)
