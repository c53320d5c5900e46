// Catch2's main, compiled once for every test executable (catch_main in tests/CMakeLists.txt).
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
