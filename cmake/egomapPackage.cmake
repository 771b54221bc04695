# Installs the CMake package of the core library (docs/packaging.md): egomapTargets.cmake (target
# egomap::egomap), egomapConfig.cmake and egomapConfigVersion.cmake under lib/cmake/egomap.
# Included from core/CMakeLists.txt after install(TARGETS egomap EXPORT egomapTargets ...).
include(CMakePackageConfigHelpers)
set(EGOMAP_CMAKE_DIR lib/cmake/egomap)
if(TARGET meshoptimizer::meshoptimizer)
  set(EGOMAP_WITH_MESHOPT ON)
else()
  set(EGOMAP_WITH_MESHOPT OFF)
endif()
if(TARGET draco::draco)
  set(EGOMAP_WITH_DRACO ON)
else()
  set(EGOMAP_WITH_DRACO OFF)
endif()
install(EXPORT egomapTargets NAMESPACE egomap:: DESTINATION ${EGOMAP_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/egomapConfig.cmake.in
  ${PROJECT_BINARY_DIR}/egomapConfig.cmake INSTALL_DESTINATION ${EGOMAP_CMAKE_DIR})
# Pre-1.0: a minor version bump may break the API, so only the same minor version is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/egomapConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/egomapConfig.cmake ${PROJECT_BINARY_DIR}/egomapConfigVersion.cmake
  DESTINATION ${EGOMAP_CMAKE_DIR})
