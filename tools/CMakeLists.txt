add_subdirectory(brdf)
add_subdirectory(gantryctl)
add_subdirectory(fit_priors)
