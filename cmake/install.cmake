# cmake --install: headers, the libraries with their exported targets and a package config
# (find_package(proprio)), the CLI, the built-in models. The Python package installs with its
# own component (python/CMakeLists.txt).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(PROPRIO_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/proprio)
set(PROPRIO_INSTALL_MODELS ${CMAKE_INSTALL_DATADIR}/proprio/models)
install(TARGETS ${PROPRIO_LIBRARIES} EXPORT proprioTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/proprio DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${PROPRIO_INSTALL_MODELS})
install(TARGETS proprio RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT proprioTargets NAMESPACE proprio:: DESTINATION ${PROPRIO_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/proprioConfig.cmake.in
  ${CMAKE_BINARY_DIR}/proprioConfig.cmake INSTALL_DESTINATION ${PROPRIO_CMAKE_DIR}
  PATH_VARS PROPRIO_INSTALL_MODELS)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/proprioConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/proprioConfig.cmake ${CMAKE_BINARY_DIR}/proprioConfigVersion.cmake
        DESTINATION ${PROPRIO_CMAKE_DIR})
