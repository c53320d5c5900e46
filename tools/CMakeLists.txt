add_subdirectory(brdf)
add_subdirectory(gantryctl)
