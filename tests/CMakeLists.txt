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
# The thread tests alone, for the ThreadSanitizer stage (the whole suite under TSan would take
# far longer than the few minutes that stage may use).
if(EGOMAP_SANITIZE_THREAD)
  add_executable(egomap_thread_tests ${CMAKE_CURRENT_SOURCE_DIR}/retarget_many_test.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/cli_batch_test.cc ${CMAKE_CURRENT_SOURCE_DIR}/test_util.cc)
  target_link_libraries(egomap_thread_tests PRIVATE egomap GTest::gtest GTest::gtest_main)
  target_include_directories(egomap_thread_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(egomap_thread_tests PRIVATE
    EGOMAP_SHARED_DIR="${EGOMAP_SHARED_DIR}"
    EGOMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    EGOMAP_BINARY_DIR="${CMAKE_BINARY_DIR}")
endif()
# --shard under GNU parallel (Debian package "parallel", scripts/bootstrap).
find_program(EGOMAP_GNU_PARALLEL parallel)
if(EGOMAP_GNU_PARALLEL)
  # moreutils also has a "parallel", with other options.
  execute_process(COMMAND ${EGOMAP_GNU_PARALLEL} --version OUTPUT_VARIABLE EGOMAP_PARALLEL_VERSION
    ERROR_QUIET)
endif()
if(EGOMAP_PARALLEL_VERSION MATCHES "GNU parallel" AND TARGET egomap_cli)
  add_test(NAME BatchShard.GnuParallel COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/batch_parallel_test.sh
    $<TARGET_FILE:egomap_cli> ${CMAKE_SOURCE_DIR})
endif()
