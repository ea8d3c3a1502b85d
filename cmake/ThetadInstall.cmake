# Install headers, libraries and a relocatable thetadConfig.cmake so that a
# downstream project can find_package(thetad CONFIG REQUIRED) and link
# thetad::core / thetad::reference.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS thetad_core thetad_reference
  EXPORT thetadTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY core/include/ reference/include/
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp")
install(EXPORT thetadTargets
  NAMESPACE thetad::
  FILE thetadTargets.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/thetad)

configure_package_config_file(cmake/thetadConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/thetadConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/thetad)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/thetadConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/thetadConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/thetadConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/thetad)
