# The Python module: proprio/_core (pybind11) beside proprio/__init__.py in
# ${CMAKE_BINARY_DIR}/python, importable with PYTHONPATH=build/python (scripts/env.sh).
set(PROPRIO_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)

pybind11_add_module(proprio_python MODULE
  src/module.cpp src/convert.cpp src/bind_model.cpp src/bind_recording.cpp
  src/bind_detection.cpp src/bind_localization.cpp src/bind_simulation.cpp
  src/bind_reaction.cpp src/bind_pipeline.cpp)
target_link_libraries(proprio_python PRIVATE proprio::proprio)
target_compile_options(proprio_python PRIVATE -Wall -Wextra)
set_target_properties(proprio_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${PROPRIO_PYTHON_DIR}/proprio)
configure_file(proprio/__init__.py ${PROPRIO_PYTHON_DIR}/proprio/__init__.py @ONLY)

# cmake --install: the package into the prefix's site-packages (lib/python3/dist-packages on
# Debian), the same layout as in the build tree.
if(NOT DEFINED PROPRIO_PYTHON_INSTALL_DIR)
  set(PROPRIO_PYTHON_INSTALL_DIR lib/python3/dist-packages)
endif()
install(TARGETS proprio_python LIBRARY DESTINATION ${PROPRIO_PYTHON_INSTALL_DIR}/proprio
        COMPONENT python)
install(FILES ${PROPRIO_PYTHON_DIR}/proprio/__init__.py
        DESTINATION ${PROPRIO_PYTHON_INSTALL_DIR}/proprio COMPONENT python)

# The pytest suite (tests/python), one CTest per file so that they run in parallel.
if(PROPRIO_BUILD_TESTS)
  execute_process(COMMAND ${PROPRIO_PYTHON} -c "import pytest" RESULT_VARIABLE pytest_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT pytest_rc EQUAL 0)
    message(WARNING "proprio: ${PROPRIO_PYTHON} has no pytest (python3-pytest): the Python "
                    "tests are not run")
  else()
    file(GLOB PROPRIO_PYTESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/python/test_*.py)
    foreach(file ${PROPRIO_PYTESTS})
      get_filename_component(name ${file} NAME_WE)
      add_test(NAME Python.${name}
               COMMAND ${PROPRIO_PYTHON} -m pytest -q -p no:cacheprovider ${file}
               WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tests/python)
      set_tests_properties(Python.${name} PROPERTIES ENVIRONMENT
        "PYTHONPATH=${PROPRIO_PYTHON_DIR};PROPRIO_CLI=$<TARGET_FILE:proprio>;PROPRIO_BUILD_DIR=${CMAKE_BINARY_DIR};MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
    endforeach()
  endif()
endif()
