# The rfulab Python package's tests (docs/python.md), added from tests/CMakeLists.txt when RFULAB_PYTHON.
# python/tests (pytest, Debian python3-pytest): against known answers and the CLI's files.
add_test(NAME python.pytest
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python.pytest PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RFULAB_BINARY=$<TARGET_FILE:rfulab>;RFULAB_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 300)
# examples/python_joint_angle.py on a small generated dataset, writing its PNG.
add_test(NAME examples.python_joint_angle
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_example.py)
set_tests_properties(examples.python_joint_angle PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RFULAB_BINARY=$<TARGET_FILE:rfulab>;RFULAB_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 300)
# pip install and pip wheel of the repository (pyproject.toml, setup.py) into a temporary --system-site-packages
# venv of this Python, reusing this build directory's rfulab_python (RFULAB_CMAKE_BUILD_DIR: only cmake --build,
# which rebuilds nothing in a built tree); the installed package imported outside the source tree without
# PYTHONPATH (check_pip_install.py).
add_test(NAME python.pip_install
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_pip_install.py ${PROJECT_VERSION})
set_tests_properties(python.pip_install PROPERTIES
  ENVIRONMENT "RFULAB_CMAKE_BUILD_DIR=${CMAKE_BINARY_DIR};RFULAB_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  LABELS "python;pip" TIMEOUT 300)
