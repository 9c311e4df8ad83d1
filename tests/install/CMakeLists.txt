# The installed package as a user sees it: install this build into a scratch prefix, move it, then
# configure, build and run tests/install/consumer against that prefix only. Not in sanitizer
# builds: the consumer is built without the sanitizer runtimes the installed library needs.
if(NOT MANIPCD_SANITIZE)
  add_test(NAME Install.ConsumerBuildsAndRunsAgainstTheMovedInstalledPackage
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-test
      -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DEXAMPLE_SOURCE=${PROJECT_SOURCE_DIR}/sim/examples/bullet_example.cpp
      -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
      -DGENERATOR=${CMAKE_GENERATOR}
      "-DPYTHON_EXECUTABLE=$<$<BOOL:${MANIPCD_HAVE_PYTHON}>:${Python_EXECUTABLE}>"
      -DPYTHON_DIR=${MANIPCD_PYTHON_INSTALL_DIR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install_test.cmake)
  set_tests_properties(Install.ConsumerBuildsAndRunsAgainstTheMovedInstalledPackage PROPERTIES TIMEOUT 600)
endif()
