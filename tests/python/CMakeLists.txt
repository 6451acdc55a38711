# The Python package's tests (tests/python/test_*.py, pytest), registered as the one ctest
# test python/pytest. It imports the package from the build tree (tools/python/), runs the
# tool beside it for comparisons, and installs the built wheel into a scratch directory.
# Reported as skipped (exit 77) where the module is not built or the interpreter lacks
# pytest or numpy; the cases that need meshio or pyvista skip themselves.
if(TARGET sharpmesh_python)
  add_test(NAME python/pytest
           COMMAND ${SHARPMESH_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py)
  set(_env "PYTHONDONTWRITEBYTECODE=1" "SHARPMESH_PYTHON_DIR=${SHARPMESH_PYTHON_DIR}")
  if(TARGET sharpmesh_tool)
    list(APPEND _env "SHARPMESH_TOOL=$<TARGET_FILE:sharpmesh_tool>")
  endif()
  if(SHARPMESH_PYTHON_WHEEL)
    list(APPEND _env "SHARPMESH_WHEEL=${SHARPMESH_PYTHON_WHEEL}")
  endif()
  set_tests_properties(python/pytest PROPERTIES
    TIMEOUT 300 SKIP_RETURN_CODE 77
    ENVIRONMENT "${_env}"
    ENVIRONMENT_MODIFICATION "PYTHONPATH=path_list_prepend:${SHARPMESH_PYTHON_DIR}")
else()
  add_test(NAME python/pytest
           COMMAND sh -c "echo 'SKIPPED: the sharpmesh Python module is not built (SHARPMESH_PYTHON off, no Python 3 headers or pybind11, or a sanitizer build)'; exit 77")
  set_tests_properties(python/pytest PROPERTIES SKIP_RETURN_CODE 77)
endif()
