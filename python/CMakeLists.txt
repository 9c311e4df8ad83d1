# The Python module `manipcd` (pybind11): the library's API with configuration batches as numpy
# arrays. Built into ${CMAKE_BINARY_DIR}/python so that `PYTHONPATH=build/python python3` finds
# it, with its type stubs beside it; installed into Debian's dist-packages by cmake --install.
# NO_EXTRAS: no link-time optimisation (the checking happens in the C++ libraries, which are not
# LTO-built; LTO only slowed the link of the module on 2 cores).
pybind11_add_module(manipcd_python MODULE NO_EXTRAS
  src/module.cpp
  src/arrays.cpp
  src/bind_model.cpp
  src/bind_checker.cpp
  src/bind_queries.cpp
  src/bind_render.cpp)
set_target_properties(manipcd_python PROPERTIES
  OUTPUT_NAME manipcd
  LIBRARY_OUTPUT_DIRECTORY ${MANIPCD_PYTHON_BUILD_DIR})
target_include_directories(manipcd_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(manipcd_python PRIVATE MANIPCD_VERSION="${PROJECT_VERSION}")
target_link_libraries(manipcd_python PRIVATE manipcd manipcd_sim manipcd_ompl manipcd_render
                      manipcd_warnings)
# The stubs travel with the module in the build tree, so that editors and mypy see them there too
# (a file dependency: a change to the stubs alone is copied, which a post-build step of the
# module would miss).
add_custom_command(OUTPUT ${MANIPCD_PYTHON_BUILD_DIR}/manipcd.pyi
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/manipcd.pyi ${MANIPCD_PYTHON_BUILD_DIR}/manipcd.pyi
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/manipcd.pyi
  VERBATIM)
add_custom_target(manipcd_python_stubs ALL DEPENDS ${MANIPCD_PYTHON_BUILD_DIR}/manipcd.pyi)
add_dependencies(manipcd_python manipcd_python_stubs)
install(TARGETS manipcd_python LIBRARY DESTINATION ${MANIPCD_PYTHON_INSTALL_DIR})
install(FILES manipcd.pyi DESTINATION ${MANIPCD_PYTHON_INSTALL_DIR})
