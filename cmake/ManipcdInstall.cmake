include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS manipcd manipcd_warnings EXPORT manipcdTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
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
