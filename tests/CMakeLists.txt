find_package(GTest REQUIRED)
file(GLOB EGOMAP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
add_executable(egomap_tests ${EGOMAP_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/test_util.cc)
target_link_libraries(egomap_tests PRIVATE egomap GTest::gtest GTest::gtest_main)
target_include_directories(egomap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/core/src)
target_compile_options(egomap_tests PRIVATE ${EGOMAP_WARNINGS})
target_compile_definitions(egomap_tests PRIVATE
  EGOMAP_SHARED_DIR="${EGOMAP_SHARED_DIR}"
  EGOMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  EGOMAP_BINARY_DIR="${CMAKE_BINARY_DIR}")
include(GoogleTest)
gtest_discover_tests(egomap_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
add_test(NAME GltfValidator.WrittenFiles COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/node/validate_glb.mjs $<TARGET_FILE:egomap_tests> ${CMAKE_BINARY_DIR}/validator-node)
if(TARGET egomap_cli)
  add_test(NAME GltfValidator.ExportedFiles COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/node/validate_export.mjs $<TARGET_FILE:egomap_cli> ${CMAKE_BINARY_DIR}/validator-export)
endif()
# tests/cli_info_test.cc runs the built CLI binary.
if(TARGET egomap_cli)
  add_dependencies(egomap_tests egomap_cli)
endif()
