# cmake -P script of the install test (tests/install/CMakeLists.txt). Fails (FATAL_ERROR) with the
# step's output when any step fails or the programs print other than expected.
function(step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}${err}" PARENT_SCOPE)
endfunction()

set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
step("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
step("configuring the consumer" ${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/consumer -G ${GENERATOR}
     -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_PREFIX_PATH=${prefix}
     -DMANIPCD_BULLET_EXAMPLE_SOURCE=${EXAMPLE_SOURCE})
step("building the consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/consumer)

# The consumer must have found the installed package, not the build tree.
file(STRINGS ${WORK_DIR}/consumer/CMakeCache.txt dir_line REGEX "^manipcd_DIR:")
if(NOT dir_line MATCHES "${prefix}/")
  message(FATAL_ERROR "the consumer found manipcd elsewhere: ${dir_line}")
endif()

step("running the consumer" ${WORK_DIR}/consumer/consumer ${prefix}/share/manipcd/assets)
if(NOT step_output MATCHES "consumer: 6 dof, 2 obstacles, home colliding 0, OMPL space dimension 6")
  message(FATAL_ERROR "unexpected consumer output:\n${step_output}")
endif()
step("running the Bullet example" ${WORK_DIR}/consumer/bullet_example)
if(NOT step_output MATCHES "step 2: link at \\(0.500, 0, 0.100\\): manifold 4 points")
  message(FATAL_ERROR "unexpected Bullet example output:\n${step_output}")
endif()
# The Python module (when built): importable from the installed dist-packages directory, with
# its type stubs beside it. (The program's lines are separated by newlines: a ';' would split the
# argument into a list in step()'s ARGN.)
if(PYTHON_EXECUTABLE)
  if(NOT EXISTS ${prefix}/${PYTHON_DIR}/manipcd.pyi)
    message(FATAL_ERROR "cmake --install put no manipcd.pyi into ${prefix}/${PYTHON_DIR}")
  endif()
  step("importing the installed Python module" ${CMAKE_COMMAND} -E env
       PYTHONPATH=${prefix}/${PYTHON_DIR} MANIPCD_ASSETS_DIR=${prefix}/share/manipcd/assets
       ${PYTHON_EXECUTABLE} -c
       "import manipcd\nprint(manipcd.__file__)\nprint(manipcd.load_scene('scene1').name)")
  if(NOT step_output MATCHES "^${prefix}/${PYTHON_DIR}/manipcd[^\n]*[.]so\nscene1")
    message(FATAL_ERROR "unexpected Python import output:\n${step_output}")
  endif()
endif()
message(STATUS "installed package: consumer and Bullet example built and ran")
file(REMOVE_RECURSE ${WORK_DIR})
