# Install rules and the CMake package config (find_package(kinema CONFIG)).
include(CMakePackageConfigHelpers)

install(DIRECTORY include/kinema DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_BINARY_DIR}/include/kinema DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS kinema_core kinema_math kinema_curve kinema_path kinema_skeleton kinema_ik kinema_mocap_camera kinema_mocap_triangulate kinema_mocap_calibrate kinema_mocap_detect kinema_mocap_studio kinema_mocap_track kinema_fit kinema_mocap_pipeline kinema_io kinema_kinema EXPORT kinemaTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS kinema RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT kinemaTargets NAMESPACE kinema:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kinema)

configure_package_config_file(cmake/kinemaConfig.cmake.in
  ${PROJECT_BINARY_DIR}/kinemaConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kinema)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/kinemaConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/kinemaConfig.cmake ${PROJECT_BINARY_DIR}/kinemaConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kinema)
