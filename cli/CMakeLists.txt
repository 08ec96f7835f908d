# The thin CLI, placed at the top of the build directory: build/rfulab.
add_executable(rfulab main.cc)
target_link_libraries(rfulab PRIVATE bench study simgen estimate eval dataset CLI11::CLI11 fmt::fmt rfulab_warnings)
set_target_properties(rfulab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
