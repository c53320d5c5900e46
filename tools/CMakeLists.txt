add_subdirectory(brdf)
