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

# The mesh reader helper is installed, and the consumer (its URDF has STL meshes) reads through it.
set(helper ${prefix}/libexec/manipcd/manipcd-mesh-reader)
if(NOT EXISTS ${helper})
  message(FATAL_ERROR "the mesh reader helper was not installed at ${helper}")
endif()
step("running the consumer" ${CMAKE_COMMAND} -E env MANIPCD_MESH_READER=${helper}
     ${WORK_DIR}/consumer/consumer ${prefix}/share/manipcd/assets)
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
# The installed tool finds the helper in ../libexec/manipcd/ by itself (MANIPCD_MESH_READER unset),
# before the build tree's: with a stand-in there that exits 7, loading a mesh obstacle fails.
set(scene ${WORK_DIR}/mesh-scene.yaml)
set(rv2fq ${prefix}/share/manipcd/assets/robots/rv2fq)
file(WRITE ${scene} "robot: ${rv2fq}/rv2fq.urdf\nsrdf: ${rv2fq}/rv2fq.srdf\n"
     "obstacles: [{name: part, pose: {xyz: [2, 0, 0]}, mesh: {file: ${rv2fq}/meshes/link1.stl}}]\n")
file(RENAME ${helper} ${helper}.real)
file(WRITE ${WORK_DIR}/stand-in/manipcd-mesh-reader "#!/bin/sh\nexit 7\n")
file(COPY ${WORK_DIR}/stand-in/manipcd-mesh-reader DESTINATION ${prefix}/libexec/manipcd
     FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=MANIPCD_MESH_READER ${prefix}/bin/manipcd
                info --scene ${scene} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "cannot read mesh: the mesh reader failed \\(exit status 7\\)")
  message(FATAL_ERROR "the installed tool did not use the helper in libexec/manipcd (${rc}):\n${out}${err}")
endif()
file(RENAME ${helper}.real ${helper})
step("running the installed tool" ${CMAKE_COMMAND} -E env --unset=MANIPCD_MESH_READER
     ${prefix}/bin/manipcd info --scene ${scene})
if(NOT step_output MATCHES "part")
  message(FATAL_ERROR "the installed tool did not list the mesh obstacle:\n${step_output}")
endif()
message(STATUS "installed package: consumer, Bullet example, tool and Python module (when built) ran")
file(REMOVE_RECURSE ${WORK_DIR})
