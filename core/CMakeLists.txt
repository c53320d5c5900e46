# The reflectance core: pure maths and data. Eigen, OpenMP, and the file formats' libraries
# (nlohmann-json, libpng) only.
add_library(brdf_core STATIC
  src/rusinkiewicz.cpp
  src/merl_grid.cpp
  src/merl_binary.cpp
  src/nbrdf.cpp
  src/material_source.cpp
  src/median.cpp
  src/large_buffer.cpp
  src/pca.cpp
  src/checksum.cpp
  src/model_file.cpp
  src/training.cpp
  src/material_split.cpp
  src/model_lookup.cpp
  src/reconstruction.cpp
  src/direction_sets.cpp
  src/directions.cpp
  src/evaluation.cpp
  src/replay_objective.cpp
  src/render.cpp
  src/sphere_mode.cpp
  src/stress.cpp
  src/analytic/fresnel.cpp
  src/analytic/microfacet.cpp
  src/analytic/lobes.cpp
  src/analytic/material.cpp
  src/analytic/generator.cpp
  src/analytic/ward.cpp
)
target_include_directories(brdf_core PUBLIC include)
target_link_libraries(brdf_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE nlohmann_json::nlohmann_json PNG::PNG)
