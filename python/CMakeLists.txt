# The Python module `balancebot` (docs/python.md): build/python/balancebot*.so,
# one translation unit of pybind11 bindings over the layers' libraries, and
# its pytest tests registered in ctest.
#
# Debian's interpreter, the one with python3-numpy, python3-pytest and
# python3-pybind11: a python3 found first on PATH (e.g. a pyenv one) may lack
# numpy. -DPython3_EXECUTABLE=... picks another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for and tested with")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
# The Python version the module is built for, for the package's dependencies (cmake/packaging.cmake).
set(BB_PYTHON3_VERSION_MAJOR ${Python3_VERSION_MAJOR} PARENT_SCOPE)
set(BB_PYTHON3_VERSION_MINOR ${Python3_VERSION_MINOR} PARENT_SCOPE)

# NO_EXTRAS: no link-time optimisation or stripping (a cheaper build); the
# symbols stay hidden but for the module's entry point.
pybind11_add_module(balancebot_python MODULE NO_EXTRAS ${CMAKE_CURRENT_SOURCE_DIR}/balancebot_module.cpp)
target_compile_options(balancebot_python PRIVATE ${BB_WARNINGS})
target_compile_definitions(balancebot_python PRIVATE BB_VERSION="${PROJECT_VERSION}")
target_link_libraries(balancebot_python PRIVATE bb_config bb_control bb_analysis bb_scenarios)
set_target_properties(balancebot_python PROPERTIES OUTPUT_NAME balancebot LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)

# pytest with the same interpreter; the tests run the program (BALANCEBOT) and
# the example script to compare what the module returns with what it writes.
add_test(NAME python.pytest
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider --basetemp=${CMAKE_BINARY_DIR}/python-tests-tmp
                 ${CMAKE_CURRENT_SOURCE_DIR}/tests
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(python.pytest PROPERTIES RESOURCE_GROUPS "${BB_FULL_CPU}"
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${CMAKE_BINARY_DIR}/python;BALANCEBOT=$<TARGET_FILE:balancebot>;BB_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
