# libFuzzer targets (docs/hardening.md). Configure a separate build directory with clang:
#   cmake -S . -B build/fuzz -DCMAKE_CXX_COMPILER=clang++ -DEGOMAP_FUZZ=ON
# (scripts/fuzz does it). The core library is instrumented for coverage and sanitized too.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "EGOMAP_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
set(EGOMAP_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer -g)
target_compile_options(egomap PRIVATE ${EGOMAP_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
set(EGOMAP_FUZZ_TARGETS fuzz_gltf fuzz_bvh fuzz_asset fuzz_measurements_json
    fuzz_calibration_json fuzz_mapping_json)
foreach(t ${EGOMAP_FUZZ_TARGETS})
  add_executable(${t} ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cc)
  target_link_libraries(${t} PRIVATE egomap)
  target_compile_options(${t} PRIVATE ${EGOMAP_FUZZ_FLAGS} -fsanitize=fuzzer ${EGOMAP_WARNINGS})
  target_link_options(${t} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
add_custom_target(fuzz_all DEPENDS ${EGOMAP_FUZZ_TARGETS})
