# cmake -P script of the install test (tests/install/CMakeLists.txt, and for a library-only build
# scripts/test-library-only.sh). Fails (FATAL_ERROR) with the step's output when any step fails or
# the programs print other than expected.
#   -DBUILD_DIR, -DWORK_DIR, -DCONSUMER_DIR, -DCXX_COMPILER, -DGENERATOR: what and where;
#   -DEXAMPLE_SOURCE: the Bullet example (full package); -DPYTHON_EXECUTABLE, -DPYTHON_DIR: the
#   Python module when built; -DLIBRARY_ONLY=ON: the package has no Bullet, OMPL or tool.
# The package is installed into one prefix and then moved to another: everything after runs from
# the moved prefix (the package is relocatable), with MANIPCD_MESH_READER unset.
function(step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}${err}" PARENT_SCOPE)
endfunction()

set(staging ${WORK_DIR}/staging)
set(prefix ${WORK_DIR}/moved/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
step("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${staging})
file(MAKE_DIRECTORY ${WORK_DIR}/moved)
file(RENAME ${staging} ${prefix})
# Nothing in the package names the prefix it was installed to.
file(GLOB_RECURSE package_files ${prefix}/lib/cmake/manipcd/*)
foreach(f ${package_files})
  file(READ ${f} text)
  string(FIND "${text}" "${staging}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "${f} names the install prefix ${staging}: the package cannot be moved")
  endif()
endforeach()
if(LIBRARY_ONLY)
  foreach(absent bin/manipcd include/manipcd/bullet include/manipcd/ompl)
    if(EXISTS ${prefix}/${absent})
      message(FATAL_ERROR "a library-only package has ${absent}")
    endif()
  endforeach()
endif()

step("configuring the consumer" ${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/consumer -G ${GENERATOR}
     -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_PREFIX_PATH=${prefix}
     -DMANIPCD_BULLET_EXAMPLE_SOURCE=${EXAMPLE_SOURCE})
step("building the consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/consumer)

# The consumer must have found the installed package, not the build tree.
file(STRINGS ${WORK_DIR}/consumer/CMakeCache.txt dir_line REGEX "^manipcd_DIR:")
if(NOT dir_line MATCHES "${prefix}/")
  message(FATAL_ERROR "the consumer found manipcd elsewhere: ${dir_line}")
endif()

# The consumer loads a scenario in one call. scene1 has STL link meshes (read through the helper)
# and a trajectory; a scene declaring self_collision_pairs gets exactly those.
set(helper ${prefix}/libexec/manipcd/manipcd-mesh-reader)
if(NOT EXISTS ${helper})
  message(FATAL_ERROR "the mesh reader helper was not installed at ${helper}")
endif()
if(LIBRARY_ONLY)
  set(ompl_part "no OMPL")
else()
  set(ompl_part "OMPL space dimension 6")
endif()
set(assets ${prefix}/share/manipcd/assets)
step("running the consumer" ${CMAKE_COMMAND} -E env --unset=MANIPCD_MESH_READER
     ${WORK_DIR}/consumer/consumer ${assets}/scenes/scene1.yaml)
if(NOT step_output MATCHES "consumer: 6 dof, 2 obstacles, [0-9]+ self pairs, 100 trajectory rows, home colliding 0, ${ompl_part}")
  message(FATAL_ERROR "unexpected consumer output:\n${step_output}")
endif()
set(rv2fq ${assets}/robots/rv2fq)
set(pairs_scene ${WORK_DIR}/self-pairs-scene.yaml)
file(WRITE ${pairs_scene} "robot: ${rv2fq}/rv2fq.urdf\nsrdf: ${rv2fq}/rv2fq.srdf\n"
     "self_collision_pairs: [[link1, link4]]\n"
     "obstacles: [{name: box, pose: {xyz: [2, 0, 0]}, box: {size: [0.1, 0.1, 0.1]}}]\n")
step("running the consumer on a scene with self pairs" ${CMAKE_COMMAND} -E env --unset=MANIPCD_MESH_READER
     ${WORK_DIR}/consumer/consumer ${pairs_scene})
if(NOT step_output MATCHES "consumer: 6 dof, 1 obstacles, 1 self pairs, 0 trajectory rows")
  message(FATAL_ERROR "the consumer did not apply the scene's self_collision_pairs:\n${step_output}")
endif()

# The consumer found the moved package's helper through the package (MANIPCD_MESH_READER unset),
# before the build tree's: with a stand-in there that exits 7, loading a mesh fails. The same for
# the installed tool, which looks in ../libexec/manipcd/ from itself.
set(scene ${WORK_DIR}/mesh-scene.yaml)
file(WRITE ${scene} "robot: ${rv2fq}/rv2fq.urdf\nsrdf: ${rv2fq}/rv2fq.srdf\n"
     "obstacles: [{name: part, pose: {xyz: [2, 0, 0]}, mesh: {file: ${rv2fq}/meshes/link1.stl}}]\n")
file(RENAME ${helper} ${helper}.real)
file(WRITE ${WORK_DIR}/stand-in/manipcd-mesh-reader "#!/bin/sh\nexit 7\n")
file(COPY ${WORK_DIR}/stand-in/manipcd-mesh-reader DESTINATION ${prefix}/libexec/manipcd
     FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=MANIPCD_MESH_READER
                ${WORK_DIR}/consumer/consumer ${scene} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "the mesh reader failed \\(exit status 7\\)")
  message(FATAL_ERROR "the consumer did not use the moved package's helper (${rc}):\n${out}${err}")
endif()
if(NOT LIBRARY_ONLY)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=MANIPCD_MESH_READER ${prefix}/bin/manipcd
                  info --scene ${scene} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 2 OR NOT err MATCHES "cannot read mesh: the mesh reader failed \\(exit status 7\\)")
    message(FATAL_ERROR "the installed tool did not use the helper in libexec/manipcd (${rc}):\n${out}${err}")
  endif()
endif()
file(RENAME ${helper}.real ${helper})

if(NOT LIBRARY_ONLY)
  step("running the Bullet example" ${WORK_DIR}/consumer/bullet_example)
  if(NOT step_output MATCHES "step 2: link at \\(0.500, 0, 0.100\\): manifold 4 points")
    message(FATAL_ERROR "unexpected Bullet example output:\n${step_output}")
  endif()
  step("running the installed tool" ${CMAKE_COMMAND} -E env --unset=MANIPCD_MESH_READER
       ${prefix}/bin/manipcd info --scene ${scene})
  if(NOT step_output MATCHES "part")
    message(FATAL_ERROR "the installed tool did not list the mesh obstacle:\n${step_output}")
  endif()
endif()
# The Python module (when built): importable from the installed dist-packages directory, with
# its type stubs beside it. (The program's lines are separated by newlines: a ';' would split the
# argument into a list in step()'s ARGN.)
if(PYTHON_EXECUTABLE AND NOT LIBRARY_ONLY)
  if(NOT EXISTS ${prefix}/${PYTHON_DIR}/manipcd.pyi)
    message(FATAL_ERROR "cmake --install put no manipcd.pyi into ${prefix}/${PYTHON_DIR}")
  endif()
  step("importing the installed Python module" ${CMAKE_COMMAND} -E env
       PYTHONPATH=${prefix}/${PYTHON_DIR} MANIPCD_ASSETS_DIR=${assets}
       ${PYTHON_EXECUTABLE} -c
       "import manipcd\nprint(manipcd.__file__)\nprint(manipcd.load_scene('scene1').name)")
  if(NOT step_output MATCHES "^${prefix}/${PYTHON_DIR}/manipcd[^\n]*[.]so\nscene1")
    message(FATAL_ERROR "unexpected Python import output:\n${step_output}")
  endif()
endif()
message(STATUS "installed package, moved to another prefix: consumer (scenario with self pairs), "
               "mesh reader helper, and (full package) Bullet example, tool, Python module ran")
file(REMOVE_RECURSE ${WORK_DIR})
