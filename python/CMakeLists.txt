# Python module `baresa` (pybind11). Built when pybind11 and the Python headers are found and
# BARESA_BUILD_PYTHON is on (default).
#
# Which interpreter: -DPython_EXECUTABLE=/path/to/python3 if given; otherwise the first of
# `python3` on PATH and /usr/bin/python3 that can import numpy (so a pyenv or venv python3
# without numpy does not shadow the Debian one that has it).
if(NOT Python_EXECUTABLE)
  find_program(BARESA_PATH_PYTHON3 NAMES python3 NO_CACHE)
  foreach(candidate IN ITEMS ${BARESA_PATH_PYTHON3} /usr/bin/python3)
    if(EXISTS "${candidate}")
      execute_process(COMMAND "${candidate}" -c "import numpy" RESULT_VARIABLE has_numpy
                      OUTPUT_QUIET ERROR_QUIET)
      if(has_numpy EQUAL 0)
        set(Python_EXECUTABLE "${candidate}" CACHE FILEPATH "Python interpreter for the baresa module")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python 3.7 COMPONENTS Interpreter Development.Module)
if(NOT Python_FOUND)
  message(STATUS "baresa Python module: skipped (no Python interpreter with headers; install python3-dev)")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "baresa Python module: skipped (pybind11 not found; install pybind11-dev)")
  return()
endif()
message(STATUS "baresa Python module: ${Python_EXECUTABLE} (Python ${Python_VERSION}), pybind11 ${pybind11_VERSION}")

file(GLOB BARESA_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no LTO (the static libraries it links are not LTO objects) and no strip.
pybind11_add_module(baresa_python MODULE NO_EXTRAS ${BARESA_PYTHON_SOURCES})
set_target_properties(baresa_python PROPERTIES OUTPUT_NAME baresa
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_compile_options(baresa_python PRIVATE -Wall -Wextra)
target_include_directories(baresa_python PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(baresa_python PRIVATE baresa)

# `cmake --install` puts the module in the interpreter's site directory, where pip installs
# (sysconfig's platlib: /usr/local/lib/python3.X/dist-packages for Debian's python3): relative
# to the install prefix when it lies under CMAKE_INSTALL_PREFIX (so `cmake --install build
# --prefix DIR` puts it in DIR/lib/python3.X/dist-packages), else as it is.
if(NOT BARESA_PYTHON_INSTALL_DIR)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import sysconfig; print(sysconfig.get_path('platlib'))"
                  OUTPUT_VARIABLE site OUTPUT_STRIP_TRAILING_WHITESPACE)
  file(TO_CMAKE_PATH "${site}" site)
  file(TO_CMAKE_PATH "${CMAKE_INSTALL_PREFIX}" prefix)
  string(FIND "${site}" "${prefix}/" at)
  if(at EQUAL 0)
    file(RELATIVE_PATH site "${prefix}" "${site}")
  endif()
  set(BARESA_PYTHON_INSTALL_DIR "${site}" CACHE STRING
      "Where cmake --install puts the baresa Python module (relative: under the prefix)")
endif()
install(TARGETS baresa_python LIBRARY DESTINATION ${BARESA_PYTHON_INSTALL_DIR} COMPONENT python)

if(BARESA_BUILD_TESTS)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import numpy, pytest"
                  RESULT_VARIABLE has_pytest OUTPUT_QUIET ERROR_QUIET)
  if(has_pytest EQUAL 0)
    add_test(NAME python
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set(python_test_env "${BARESA_TEST_ENV};PYTHONPATH=${CMAKE_BINARY_DIR}/python;BARESA_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
    if(BARESA_SANITIZE)
      # An instrumented module loaded by an uninstrumented interpreter needs the sanitizer
      # runtimes first in the process (ASan aborts otherwise).
      execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                      OUTPUT_VARIABLE asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
      execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so
                      OUTPUT_VARIABLE ubsan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
      set(python_test_env "${python_test_env};LD_PRELOAD=${asan_runtime}:${ubsan_runtime}")
    endif()
    set_tests_properties(python PROPERTIES TIMEOUT ${BARESA_TEST_TIMEOUT} ENVIRONMENT "${python_test_env}")
  else()
    message(STATUS "baresa Python tests: skipped (${Python_EXECUTABLE} lacks numpy or pytest)")
  endif()
endif()
