include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# The stage libraries as manipcd::<stage> (core, geometry, robot, scene, collision, gpu, and
# bullet_ext, ompl when built), the umbrella manipcd::manipcd (core .. gpu). The system packages
# are found again by the user's configure (manipcdConfig.cmake, cmake/manipcdThirdParty.cmake), and
# every path in the package is relative to it, so the installed prefix can be moved.
set(_manipcd_install_targets manipcd manipcd_core manipcd_geometry manipcd_robot manipcd_scene
    manipcd_collision manipcd_gpu)
foreach(_manipcd_stage bullet_ext ompl)
  if(TARGET manipcd_${_manipcd_stage})
    list(APPEND _manipcd_install_targets manipcd_${_manipcd_stage})
  endif()
endforeach()
install(TARGETS ${_manipcd_install_targets}
        EXPORT manipcdTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The mesh reader helper (geometry stage), found by the library in ../libexec/manipcd/ from the
# program, or through the package (manipcdConfig.cmake) for programs built against it.
install(TARGETS manipcd_mesh_reader RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/manipcd)
# The public headers of the stages this build has.
set(_manipcd_header_dirs core geometry robot scene collision gpu)
if(MANIPCD_WITH_BULLET)
  list(APPEND _manipcd_header_dirs bullet)
endif()
if(MANIPCD_WITH_OMPL)
  list(APPEND _manipcd_header_dirs ompl)
endif()
foreach(_manipcd_dir ${_manipcd_header_dirs})
  install(DIRECTORY include/manipcd/${_manipcd_dir} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/manipcd)
endforeach()
install(DIRECTORY assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/manipcd/assets)
install(EXPORT manipcdTargets NAMESPACE manipcd:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/manipcd)
configure_package_config_file(cmake/manipcdConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/manipcdConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/manipcd
  PATH_VARS CMAKE_INSTALL_LIBEXECDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/manipcdConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/manipcdConfig.cmake
        ${CMAKE_CURRENT_BINARY_DIR}/manipcdConfigVersion.cmake
        cmake/manipcdThirdParty.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/manipcd)
