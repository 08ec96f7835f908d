# The install tree as a user gets it (tests/install/check_install.sh): cmake --install into a prefix that is
# then moved, the installed CLI run from there, and consumer/ built with find_package(rfulab CONFIG) against it.
# Needs every installed target built; off with -DRFULAB_SYSTEM_TESTS=OFF (and in sanitizer builds, whose
# libraries a plain consumer cannot link).
add_test(NAME install.tree
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_install.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tree
                 ${PROJECT_VERSION} ${CMAKE_CXX_COMPILER} ${CMAKE_CXX_COMPILER_LAUNCHER})
set_tests_properties(install.tree PROPERTIES TIMEOUT 300)

# The .deb (tests/install/check_deb.sh): cpack -G DEB, its fields and file list.
add_test(NAME install.deb
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_deb.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/deb
                 ${PROJECT_VERSION})
set_tests_properties(install.deb PROPERTIES TIMEOUT 300)
