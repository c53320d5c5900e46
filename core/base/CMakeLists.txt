# What every layer uses: errors (InputError, Cancelled), the one home of unit conversions, input files
# read with a size limit, suggestions for mistyped names, output files written atomically, content checksums (libxxhash), files trusted
# while unchanged since they were checked, the seeded
# random generator and ConfigNode, the typed JSON reader whose errors name file, pointer, value and
# bound. The standard library, nlohmann-json and libxxhash only.
add_library(gantry_base STATIC
  src/checksum.cpp
  src/closest_names.cpp
  src/utc_time.cpp
  src/input_file.cpp
  src/output_file.cpp
  src/config_node.cpp
  src/request_fields.cpp
  src/verified_files.cpp
)
target_include_directories(gantry_base PUBLIC include)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
target_link_libraries(gantry_base PUBLIC nlohmann_json::nlohmann_json PRIVATE PkgConfig::XXHASH)
