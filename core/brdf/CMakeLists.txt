# The reflectance core: pure maths and data on top of base/. Eigen, OpenMP and libpng only.
# The file formats and what their readers fill (directions): all that the fuzz build (scripts/fuzz)
# compiles; the rest is the estimation maths. generated/ holds code written by tools (fit_priors), never
# edited by hand (docs/model.md has the command that regenerates it).
set(brdf_format_sources
  src/rusinkiewicz.cpp
  src/merl_grid.cpp
  src/merl_binary.cpp
  src/nbrdf.cpp
  src/material_source.cpp
  src/model_file.cpp
  src/dirs_file.cpp
  src/model_lookup.cpp
  src/grid_material.cpp
  src/instrument_geometry.cpp
  src/direction_sets.cpp
  src/directions.cpp
  src/replay_objective.cpp
  src/direction_source.cpp
  src/named_sets.cpp
)
set(brdf_maths_sources
  src/median.cpp
  src/large_buffer.cpp
  src/pca.cpp
  src/training.cpp
  src/material_split.cpp
  src/reconstruction.cpp
  src/kernel_prior.cpp
  src/evaluation.cpp
  src/settings_cv.cpp
  src/outliers.cpp
  src/image_difference.cpp
  src/render.cpp
  src/sphere_mode.cpp
  src/stress.cpp
  src/holdout_sets.cpp
  src/analytic/fresnel.cpp
  src/analytic/microfacet.cpp
  src/analytic/lobe_shape.cpp
  src/analytic/lobes.cpp
  src/analytic/material.cpp
  src/analytic/two_lobe.cpp
  src/analytic/priors.cpp
  generated/fitted_priors.cpp
  src/analytic/generator.cpp
  src/analytic/samples.cpp
  src/analytic/ward.cpp
)
if(GANTRY_FUZZ)
  add_library(brdf_core STATIC ${brdf_format_sources})
else()
  add_library(brdf_core STATIC ${brdf_format_sources} ${brdf_maths_sources})
endif()
target_include_directories(brdf_core PUBLIC include)
target_link_libraries(brdf_core PUBLIC gantry_base Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE PNG::PNG)
