cmake_minimum_required(VERSION 3.25)
project(gantry_reflectance VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Executables land in build/bin (the command-line contract).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(GANTRY_WERROR "Treat warnings as errors" ON)
option(GANTRY_AVX2 "Use AVX2/FMA (x86-64-v3) when the build machine has them" ON)
option(GANTRY_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The fuzz build (scripts/fuzz): clang, libFuzzer and both sanitizers; only the libraries the parsers
# live in and tests/fuzz are built.
option(GANTRY_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
# Programmer errors abort loudly in every build, Release (the default, CI's) included: assert() stays
# on. Eigen's own index checks stay off (EIGEN_NO_DEBUG): they are in every inner loop.
option(GANTRY_ASSERTS "Keep assert() on in Release builds" ON)
if(GANTRY_ASSERTS)
  foreach(flags CMAKE_CXX_FLAGS_RELEASE CMAKE_CXX_FLAGS_RELWITHDEBINFO CMAKE_CXX_FLAGS_MINSIZEREL)
    string(REPLACE "-DNDEBUG" "" ${flags} "${${flags}}")
  endforeach()
  add_compile_definitions(EIGEN_NO_DEBUG)
endif()

add_compile_options(-Wall -Wextra)
if(GANTRY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GANTRY_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(GANTRY_WERROR OFF)
  # Line tables only: a sanitizer's report names file and line; full debug information costs compile
  # time no report uses.
  foreach(flags CMAKE_C_FLAGS_RELWITHDEBINFO CMAKE_CXX_FLAGS_RELWITHDEBINFO)
    string(REGEX REPLACE "(^| )-g( |$)" " " ${flags} "${${flags}}")
  endforeach()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -gline-tables-only -Wno-unknown-pragmas)
  add_link_options(-fsanitize=address,undefined)
elseif(GANTRY_SANITIZE)
  # Sanitizer instrumentation makes GCC 12 report false -Wmaybe-uninitialized (std::regex, std::function).
  set(GANTRY_WERROR OFF)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GANTRY_WERROR)
  add_compile_options(-Werror)
endif()
# A unity build compiles each target's files in batches, one translation unit per batch: the heavy
# headers (Eigen, nlohmann/json, CLI11, Catch2) are parsed once per batch, not once per file.
# scripts/setup uses batches of 32 (everything on 2 cores in 298 s against 342 s with CMake's 8,
# docs/benchmarks.md); scripts/fuzz keeps 8 (its small fuzz targets: larger batches leave a core idle).
# Names in a file's anonymous namespace must be unique within its target. GCC's -Wsubobject-linkage
# takes an included .cpp for a header, so it is off there.
if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-subobject-linkage)
endif()
# x86-64-v3 rather than -march=native: GCC 12 gives false -Warray-bounds with Eigen's AVX-512 code,
# and v3 binaries run on any AVX2 machine. Only enabled when this CPU has AVX2 and FMA.
if(GANTRY_AVX2 AND EXISTS /proc/cpuinfo)
  file(READ /proc/cpuinfo GANTRY_CPUINFO)
  if(GANTRY_CPUINFO MATCHES " avx2 " AND GANTRY_CPUINFO MATCHES " fma ")
    add_compile_options(-march=x86-64-v3)
  endif()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
if(GANTRY_FUZZ)
  # One input at a time: the parallel loops run serially (OpenMP pragmas ignored).
  add_library(OpenMP::OpenMP_CXX INTERFACE IMPORTED)
else()
  find_package(OpenMP REQUIRED COMPONENTS CXX)
endif()
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(PNG REQUIRED)

# Where tests and benchmarks find the measured data (never copied into the repository).
set(GANTRY_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "The shared measured data")

# The built-in default model: trained by the build on the project's own analytic database.
set(GANTRY_DEFAULT_MODEL "${CMAKE_BINARY_DIR}/default.model")

if(GANTRY_FUZZ)
  add_subdirectory(hw)
  add_subdirectory(core)
  add_subdirectory(drivers)
  add_subdirectory(daemon)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(hw)
add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(sim)
add_subdirectory(cli)
add_subdirectory(tools)
add_subdirectory(daemon)
add_subdirectory(bench)

add_custom_command(OUTPUT ${GANTRY_DEFAULT_MODEL}
  COMMAND brdf train --builtin 200 --out ${GANTRY_DEFAULT_MODEL}
  DEPENDS brdf
  COMMENT "Training the built-in default model (200 analytic materials)")
add_custom_target(default_model ALL DEPENDS ${GANTRY_DEFAULT_MODEL})

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# The training depends on the brdf tool alone, so that `scripts/main` builds only what the main job
# needs (gantryd and this model, not the tests). Under `make -j2` it may run beside a compile job
# (53 s instead of 32 s alone, docs/benchmarks.md); the build's wall time is the same.
