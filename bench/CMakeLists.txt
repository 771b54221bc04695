file(GLOB EGOMAP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
if(EGOMAP_BENCH_SOURCES)
  add_executable(egomap_bench ${EGOMAP_BENCH_SOURCES})
  target_link_libraries(egomap_bench PRIVATE egomap benchmark::benchmark benchmark::benchmark_main)
  # The stage benchmarks include the engine's headers (core/src/engine), as the tests do.
  target_include_directories(egomap_bench PRIVATE ${CMAKE_SOURCE_DIR}/core/src)
  target_compile_definitions(egomap_bench PRIVATE EGOMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    EGOMAP_SHARED_DIR="${EGOMAP_SHARED_DIR}")
  set_target_properties(egomap_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
