# fit-priors: the development-time fitter of the built-in database's priors (docs/model.md).
add_library(fit_priors_lib STATIC two_lobe_fit.cpp family_priors.cpp)
target_include_directories(fit_priors_lib PUBLIC .)
target_link_libraries(fit_priors_lib PUBLIC brdf_core)
add_executable(fit-priors main.cpp)
target_link_libraries(fit-priors PRIVATE fit_priors_lib gantry_cli nlohmann_json::nlohmann_json)
