# A project of its own that uses an installed rfulab (tests/install/check_install.sh builds it against
# the install tree; docs/install.md shows it).
cmake_minimum_required(VERSION 3.25)
project(rfulab_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(rfulab 0.1 CONFIG REQUIRED)

add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE rfulab::rfu rfulab::dataset rfulab::simgen)
