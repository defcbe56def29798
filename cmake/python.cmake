# Finds the Python the module is built for and tested with, and pybind11; adds python/ when
# both are there. The interpreter is PROPRIO_PYTHON when set, else the first of python3 on
# PATH and /usr/bin/python3 that imports NumPy (a pyenv or virtualenv python3 without NumPy
# must not hide Debian's, whose python3-numpy the quick start installs).
if(NOT PROPRIO_PYTHON)
  find_program(PROPRIO_PYTHON3_ON_PATH python3)
  foreach(candidate ${PROPRIO_PYTHON3_ON_PATH} /usr/bin/python3)
    execute_process(COMMAND ${candidate} -c "import numpy" RESULT_VARIABLE numpy_rc
                    OUTPUT_QUIET ERROR_QUIET)
    if(numpy_rc EQUAL 0)
      set(PROPRIO_PYTHON ${candidate} CACHE FILEPATH "Python interpreter of the proprio module")
      break()
    endif()
  endforeach()
endif()
if(NOT PROPRIO_PYTHON)
  message(STATUS "proprio: no python3 with NumPy found, the Python module is not built")
  return()
endif()
set(Python_EXECUTABLE ${PROPRIO_PYTHON})
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "proprio: pybind11 or the Python headers not found, the Python module is not "
                 "built")
  return()
endif()
set(PROPRIO_PYTHON_VERSION "${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}")
message(STATUS "proprio: Python module for ${PROPRIO_PYTHON} (pybind11 ${pybind11_VERSION})")
set(PROPRIO_HAVE_PYTHON ON)
add_subdirectory(python)
