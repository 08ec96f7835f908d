# python: the `rfulab` Python package (docs/python.md), a pybind11 extension over the libraries plus
# python/rfulab/*.py, assembled in <build>/python/rfulab; use it with PYTHONPATH=<build>/python.
# Debian: pybind11-dev (its CMake config), python3-dev; Python is /usr/bin/python3 (numpy).
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the rfulab package is built for")
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

# The extension is a shared object: the static libraries it links must be position independent
# (only these targets; the rest of the build keeps its flags and its ccache entries).
set_target_properties(rfu dataset simgen eval estimate PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(RFULAB_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/rfulab)
pybind11_add_module(rfulab_python MODULE NO_EXTRAS  # no LTO or strip, the libraries' flags
  src/module.cc
  src/convert.cc
  src/bind_errors.cc
  src/bind_quat.cc
  src/bind_filters.cc
  src/bind_joint.cc
  src/bind_rfu.cc
  src/bind_dataset.cc
  src/bind_pipeline.cc)
target_link_libraries(rfulab_python PRIVATE rfu dataset simgen eval estimate nlohmann_json::nlohmann_json
                      fmt::fmt rfulab_warnings)
target_include_directories(rfulab_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
set_target_properties(rfulab_python PROPERTIES
  OUTPUT_NAME _rfulab
  LIBRARY_OUTPUT_DIRECTORY ${RFULAB_PYTHON_DIR})

# The pure-Python part, copied next to the extension at build time.
file(GLOB RFULAB_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rfulab/*.py)
set(RFULAB_PYTHON_COPIES)
foreach(src IN LISTS RFULAB_PYTHON_SOURCES)
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${RFULAB_PYTHON_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${RFULAB_PYTHON_DIR}/${name}
                     DEPENDS ${src} COMMENT "rfulab python: ${name}")
  list(APPEND RFULAB_PYTHON_COPIES ${RFULAB_PYTHON_DIR}/${name})
endforeach()
add_custom_target(rfulab_python_files ALL DEPENDS ${RFULAB_PYTHON_COPIES})
add_dependencies(rfulab_python rfulab_python_files)

# Its tests: python/tests/CMakeLists.txt, added from tests/CMakeLists.txt (where testing is enabled).
