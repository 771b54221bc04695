# The egomap WebAssembly module (Emscripten + Embind). Configure with
#   emcmake cmake -S . -B build/wasm -DEGOMAP_WASM=ON && cmake --build build/wasm
# (scripts/build-wasm does both). Outputs go to build/wasm/dist/:
#   egomap_wasm.mjs + egomap_wasm.wasm            ES module for the browser (web, worker)
#   egomap_wasm_node.cjs + egomap_wasm_node.wasm  CommonJS build for Node (tests, bench)
#   egomap.js, egomap.d.ts                        the hand-written wrapper and its types
# With EGOMAP_BUILD_TESTS=ON it also builds the GoogleTest suite for Node (egomap_tests_wasm.js).

# Debian's Emscripten sysroot hides /usr/include: expose only the header folders the core needs
# through a folder of links, added to the core as a SYSTEM include.
set(EGOMAP_WASM_HEADERS_DIR ${CMAKE_BINARY_DIR}/wasm-include)
file(MAKE_DIRECTORY ${EGOMAP_WASM_HEADERS_DIR})
foreach(header_entry glm nlohmann)
  if(NOT EXISTS ${EGOMAP_WASM_HEADERS_DIR}/${header_entry})
    file(CREATE_LINK /usr/include/${header_entry} ${EGOMAP_WASM_HEADERS_DIR}/${header_entry} SYMBOLIC)
  endif()
endforeach()
if(NOT EGOMAP_WASM_INCLUDE_DIR)
  # core/CMakeLists.txt read the (then empty) variable before this folder was configured.
  target_include_directories(egomap SYSTEM PUBLIC ${EGOMAP_WASM_HEADERS_DIR})
endif()

# The SIMD128 build is a second build folder (scripts/build-wasm) whose outputs are named *_simd
# and written into the plain build's dist/, so egomap.js finds both next to it.
set(EGOMAP_WASM_DIST ${CMAKE_BINARY_DIR}/dist CACHE PATH "Where the module and wrapper go")
file(MAKE_DIRECTORY ${EGOMAP_WASM_DIST})
if(EGOMAP_WASM_SIMD)
  set(EGOMAP_WASM_SUFFIX _simd)
else()
  set(EGOMAP_WASM_SUFFIX "")
endif()

# Release flags: no exceptions (Debian's default), memory that may grow, a factory function.
set(EGOMAP_WASM_LINK_FLAGS
  --bind
  -sALLOW_MEMORY_GROWTH=1
  -sMODULARIZE=1
  -sEXPORT_NAME=createEgomapWasm
  -sFILESYSTEM=0
  -sMALLOC=emmalloc)

add_library(egomap_bindings OBJECT bindings.cc)
target_link_libraries(egomap_bindings PUBLIC egomap)
target_compile_options(egomap_bindings PRIVATE ${EGOMAP_WARNINGS})

# Browser: an ES module.
add_executable(egomap_wasm $<TARGET_OBJECTS:egomap_bindings>)
target_link_libraries(egomap_wasm PRIVATE egomap)
target_link_options(egomap_wasm PRIVATE ${EGOMAP_WASM_LINK_FLAGS} -sEXPORT_ES6=1
  -sENVIRONMENT=web,worker)
set_target_properties(egomap_wasm PROPERTIES OUTPUT_NAME egomap_wasm${EGOMAP_WASM_SUFFIX} SUFFIX ".mjs"
  RUNTIME_OUTPUT_DIRECTORY ${EGOMAP_WASM_DIST})

# Node: CommonJS (the ES6 output needs __dirname under Node). Linked as .js, renamed to .cjs
# because the repository's package.json says "type": "module".
add_executable(egomap_wasm_node $<TARGET_OBJECTS:egomap_bindings>)
target_link_libraries(egomap_wasm_node PRIVATE egomap)
target_link_options(egomap_wasm_node PRIVATE ${EGOMAP_WASM_LINK_FLAGS} -sENVIRONMENT=node)
set(EGOMAP_WASM_NODE_NAME egomap_wasm_node${EGOMAP_WASM_SUFFIX})
set_target_properties(egomap_wasm_node PROPERTIES OUTPUT_NAME ${EGOMAP_WASM_NODE_NAME} SUFFIX ".js"
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/node)
add_custom_command(TARGET egomap_wasm_node POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_BINARY_DIR}/node/${EGOMAP_WASM_NODE_NAME}.js
          ${EGOMAP_WASM_DIST}/${EGOMAP_WASM_NODE_NAME}.cjs
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_BINARY_DIR}/node/${EGOMAP_WASM_NODE_NAME}.wasm
          ${EGOMAP_WASM_DIST}/${EGOMAP_WASM_NODE_NAME}.wasm)

# The hand-written wrapper and its types, next to the module they load.
add_custom_target(egomap_wasm_wrapper ALL
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/egomap.js
          ${CMAKE_CURRENT_SOURCE_DIR}/egomap.d.ts ${CMAKE_CURRENT_SOURCE_DIR}/gltf_decode.js
          ${EGOMAP_WASM_DIST}/
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/egomap.js ${CMAKE_CURRENT_SOURCE_DIR}/egomap.d.ts
          ${CMAKE_CURRENT_SOURCE_DIR}/gltf_decode.js)

# The GoogleTest suite compiled with Emscripten, run under Node. NODERAWFS gives the tests the real
# file system (../shared and the repository), which test_util reads with std::ifstream.
if(EGOMAP_BUILD_TESTS AND EXISTS /usr/src/googletest/googletest/src/gtest-all.cc)
  file(GLOB EGOMAP_WASM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*_test.cc)
  add_executable(egomap_tests_wasm ${EGOMAP_WASM_TEST_SOURCES} ${CMAKE_SOURCE_DIR}/tests/test_util.cc
    /usr/src/googletest/googletest/src/gtest-all.cc
    /usr/src/googletest/googletest/src/gtest_main.cc)
  target_include_directories(egomap_tests_wasm PRIVATE ${CMAKE_SOURCE_DIR}/tests
    ${CMAKE_SOURCE_DIR}/core/src /usr/src/googletest/googletest)
  target_include_directories(egomap_tests_wasm SYSTEM PRIVATE /usr/src/googletest/googletest/include)
  target_link_libraries(egomap_tests_wasm PRIVATE egomap)
  # The core keeps -O3; the test code itself at -O1 compiles several times faster under em++.
  target_compile_options(egomap_tests_wasm PRIVATE -O1)
  target_compile_definitions(egomap_tests_wasm PRIVATE
    EGOMAP_SHARED_DIR="${EGOMAP_SHARED_DIR}"
    EGOMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    EGOMAP_BINARY_DIR="${CMAKE_BINARY_DIR}"
    GTEST_HAS_PTHREAD=0)
  target_link_options(egomap_tests_wasm PRIVATE -sALLOW_MEMORY_GROWTH=1 -sNODERAWFS=1
    -sENVIRONMENT=node -sEXIT_RUNTIME=1 --pre-js ${CMAKE_CURRENT_SOURCE_DIR}/node_pre.js)
  set_target_properties(egomap_tests_wasm PROPERTIES LINK_DEPENDS
    ${CMAKE_CURRENT_SOURCE_DIR}/node_pre.js)
  set_target_properties(egomap_tests_wasm PROPERTIES SUFFIX ".js"
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tests)
  # The .js loads under Node with "type": "module" above it only when named .cjs.
  add_custom_command(TARGET egomap_tests_wasm POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_BINARY_DIR}/tests/egomap_tests_wasm.js
            ${CMAKE_CURRENT_BINARY_DIR}/tests/egomap_tests_wasm.cjs)
endif()
