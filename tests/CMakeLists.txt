include(Catch)
add_subdirectory(core)
