include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# manipcd::manipcd, manipcd::bullet_ext (our Bullet narrow phase; manipcd::bullet carries Bullet's
# float64 libraries and BT_USE_DOUBLE_PRECISION) and manipcd::ompl (planning; manipcd::ompl_thirdparty
# carries libompl). The two wrappers hold absolute paths of the system packages, which a user
# of the installed package has from the same Debian packages.
set_target_properties(manipcd_bullet PROPERTIES EXPORT_NAME bullet)
set_target_properties(manipcd_bullet_ext PROPERTIES EXPORT_NAME bullet_ext)
set_target_properties(manipcd_ompl PROPERTIES EXPORT_NAME ompl)
set_target_properties(manipcd_ompl_thirdparty PROPERTIES EXPORT_NAME ompl_thirdparty)
install(TARGETS manipcd manipcd_warnings manipcd_bullet manipcd_bullet_ext manipcd_ompl manipcd_ompl_thirdparty
        EXPORT manipcdTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The mesh reader helper, found by the library in ../libexec/manipcd/ from the program or library.
install(TARGETS manipcd_mesh_reader RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/manipcd)
install(DIRECTORY include/manipcd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/manipcd/assets)
install(EXPORT manipcdTargets NAMESPACE manipcd:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/manipcd)
configure_package_config_file(cmake/manipcdConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/manipcdConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/manipcd)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/manipcdConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/manipcdConfig.cmake
        ${CMAKE_CURRENT_BINARY_DIR}/manipcdConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/manipcd)
