# The pytest suite of the Python module, one ctest entry per test file (so that ctest -j runs
# them side by side). They import the module from the build tree and run the CLI beside it.
execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy"
                RESULT_VARIABLE _manipcd_pytest_missing OUTPUT_QUIET ERROR_QUIET)
if(_manipcd_pytest_missing)
  message(WARNING "${Python_EXECUTABLE} cannot import pytest and numpy: the python_* tests will "
                  "fail (Debian: apt install python3-pytest python3-numpy)")
endif()
foreach(file test_cli_equality test_batch test_errors test_queries test_render test_stubs)
  add_test(NAME python_${file}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/${file}.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python_${file} PROPERTIES
    TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${MANIPCD_PYTHON_BUILD_DIR};MANIPCD_CLI=$<TARGET_FILE:manipcd_cli>;PYTHONDONTWRITEBYTECODE=1")
endforeach()
