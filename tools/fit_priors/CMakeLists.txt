# fit-priors: the development-time fitter of the built-in database's priors (docs/model.md).
add_executable(fit-priors main.cpp two_lobe_fit.cpp family_priors.cpp)
target_link_libraries(fit-priors PRIVATE brdf_core gantry_cli nlohmann_json::nlohmann_json)
