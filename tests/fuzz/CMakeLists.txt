# One fuzz target per parser (docs/reliability.md).
#  - The ordinary build links every target into fuzz_replay, a test that feeds each target every seed
#    in corpus/TARGET and every kept crash in regressions/TARGET.
#  - The fuzz build (-DGANTRY_FUZZ=ON, clang; scripts/fuzz) links each target with libFuzzer.
set(GANTRY_FUZZ_TARGETS
  merl_binary nbrdf_json model_file gantry_config samples_json dirs_json mask
  register_map light_protocol grbl_status pixel_payload scan_request journal scan_folder plan_cache budget_table)

if(GANTRY_FUZZ)
  foreach(t IN LISTS GANTRY_FUZZ_TARGETS)
    add_executable(fuzz_${t} targets/${t}.cpp)
    target_include_directories(fuzz_${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(fuzz_${t} PRIVATE GANTRY_LIBFUZZER)
    target_link_libraries(fuzz_${t} PRIVATE gantry_driver_config gantry_formats)
    target_compile_definitions(fuzz_${t} PRIVATE GANTRY_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
else()
  list(TRANSFORM GANTRY_FUZZ_TARGETS PREPEND targets/ OUTPUT_VARIABLE sources)
  list(TRANSFORM sources APPEND .cpp)
  add_executable(fuzz_replay replay_main.cpp ${sources})
  target_include_directories(fuzz_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_replay PRIVATE gantry_driver_config gantry_formats)
  target_compile_definitions(fuzz_replay PRIVATE GANTRY_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_test(NAME fuzz_replay COMMAND fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
endif()
