add_subdirectory(rfu)
