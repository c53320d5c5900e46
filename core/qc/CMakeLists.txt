# Quality control on top of the reflectance core: multi-angle CIELAB and CIEDE2000 (ASTM E2194), specular
# gloss (ASTM D523), their posterior uncertainty and the pass/fail verdicts. The fuzz build compiles
# the colour maths and the verdict reader only.
set(qc_format_sources src/colour.cpp src/verdict.cpp)
set(qc_maths_sources src/difference_scale.cpp src/figures.cpp src/posterior_precision.cpp src/prediction.cpp)
if(GANTRY_FUZZ)
  add_library(brdf_qc STATIC ${qc_format_sources})
else()
  add_library(brdf_qc STATIC ${qc_format_sources} ${qc_maths_sources})
endif()
target_include_directories(brdf_qc PUBLIC include)
target_link_libraries(brdf_qc PUBLIC brdf_core)
