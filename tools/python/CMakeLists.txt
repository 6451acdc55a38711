# The Python package `sharpmesh` (docs/python.md): the compiled core sharpmesh._core
# (pybind11) and the Python side (sharpmesh/*.py), laid out as a package in
# ${CMAKE_CURRENT_BINARY_DIR} (import it with PYTHONPATH pointing there), plus a wheel of
# it in ${CMAKE_CURRENT_BINARY_DIR}/dist for `python3 -m pip install`.
#
# pybind11 because it is header-only and packaged by Debian (pybind11-dev), converts numpy
# arrays without copies we do not ask for, and maps C++ exceptions to Python ones.
#
# Built where Python 3 (with its headers) and pybind11 are found; not with the sanitizers
# (an ASan-instrumented module cannot be loaded by an uninstrumented interpreter) or the
# fuzzer build.
if(SHARPMESH_SANITIZE OR SHARPMESH_BUILD_FUZZERS)
  message(STATUS "sharpmesh Python module: not built with SHARPMESH_SANITIZE or SHARPMESH_BUILD_FUZZERS")
  return()
endif()

# The interpreter: Python_EXECUTABLE when given; otherwise, where several python3 are on
# PATH (pyenv, conda, a venv before the system's), the first that imports numpy, since
# the module hands out numpy arrays; otherwise FindPython's choice.
if(NOT Python_EXECUTABLE)
  string(REPLACE ":" ";" _path "$ENV{PATH}")
  foreach(_dir IN LISTS _path)
    if(_dir AND EXISTS "${_dir}/python3" AND NOT IS_DIRECTORY "${_dir}/python3")
      execute_process(COMMAND "${_dir}/python3" -c "import numpy"
                      RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET TIMEOUT 30)
      if(_rc EQUAL 0)
        set(Python_EXECUTABLE "${_dir}/python3" CACHE FILEPATH "The Python the sharpmesh module is built for")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module QUIET)
if(NOT Python_FOUND)
  message(STATUS "sharpmesh Python module: not built (no Python 3 interpreter with its headers: python3-dev)")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "sharpmesh Python module: not built (pybind11 not found: pybind11-dev)")
  return()
endif()
message(STATUS "sharpmesh Python module: for ${Python_EXECUTABLE} (Python ${Python_VERSION}), pybind11 ${pybind11_VERSION}")

set(SHARPMESH_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "Where the built sharpmesh package lives")
set(SHARPMESH_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "The Python the sharpmesh module is built for")

file(GLOB _py_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation of the whole library again, no stripping.
pybind11_add_module(sharpmesh_python MODULE NO_EXTRAS ${_py_src})
set_target_properties(sharpmesh_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/sharpmesh
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(sharpmesh_python PRIVATE sharpmesh::sharpmesh)
target_compile_definitions(sharpmesh_python PRIVATE SHARPMESH_VERSION="${PROJECT_VERSION}")
sharpmesh_warnings(sharpmesh_python)

# The Python side, copied beside the module.
file(GLOB _py_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sharpmesh/*.py)
set(_py_copies "")
foreach(_f IN LISTS _py_files)
  get_filename_component(_name ${_f} NAME)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/sharpmesh/${_name})
  add_custom_command(OUTPUT ${_out} COMMAND ${CMAKE_COMMAND} -E copy ${_f} ${_out}
                     DEPENDS ${_f} COMMENT "sharpmesh package: ${_name}")
  list(APPEND _py_copies ${_out})
endforeach()
add_custom_target(sharpmesh_python_files ALL DEPENDS ${_py_copies})
add_dependencies(sharpmesh_python sharpmesh_python_files)

# The wheel: sharpmesh-VERSION-TAG.whl, for this interpreter and platform (it links the
# distribution's oneTBB, spdlog and fmt dynamically, everything of sharpmesh statically).
execute_process(COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/make_wheel.py --tag
                OUTPUT_VARIABLE _tag OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc)
if(_rc EQUAL 0 AND _tag)
  set(_wheel ${CMAKE_CURRENT_BINARY_DIR}/dist/sharpmesh-${PROJECT_VERSION}-${_tag}.whl)
  set(SHARPMESH_PYTHON_WHEEL ${_wheel} CACHE INTERNAL "The built wheel of the sharpmesh package")
  add_custom_command(
    OUTPUT ${_wheel}
    COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/make_wheel.py
            --package ${CMAKE_CURRENT_BINARY_DIR}/sharpmesh --version ${PROJECT_VERSION}
            --output ${_wheel}
    DEPENDS sharpmesh_python ${_py_files} ${CMAKE_CURRENT_SOURCE_DIR}/make_wheel.py
    COMMENT "sharpmesh package: the wheel dist/sharpmesh-${PROJECT_VERSION}-${_tag}.whl")
  add_custom_target(sharpmesh_python_wheel ALL DEPENDS ${_wheel})
  add_dependencies(sharpmesh_python_wheel sharpmesh_python_files)
else()
  unset(SHARPMESH_PYTHON_WHEEL CACHE)
  message(STATUS "sharpmesh Python module: no wheel (make_wheel.py --tag failed)")
endif()
