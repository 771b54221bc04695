# The egomap core: a static library. Sources are globbed so each stage is one file under src/.
file(GLOB_RECURSE EGOMAP_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(egomap STATIC ${EGOMAP_CORE_SOURCES})
add_library(egomap::egomap ALIAS egomap)
target_include_directories(egomap PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_include_directories(egomap PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(egomap PUBLIC cxx_std_17)
target_compile_definitions(egomap PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)

if(EGOMAP_WASM)
  # Debian's Emscripten sysroot hides /usr/include: the wasm build exposes only the header folders
  # it needs through a folder of links (see wasm/CMakeLists.txt).
  target_include_directories(egomap SYSTEM PUBLIC ${EGOMAP_WASM_INCLUDE_DIR})
  target_compile_definitions(egomap PRIVATE EGOMAP_NO_MESHOPT EGOMAP_NO_DRACO)
else()
  find_package(nlohmann_json 3 REQUIRED)
  target_link_libraries(egomap PRIVATE nlohmann_json::nlohmann_json)
  # RetargetMany's worker threads (std::thread).
  find_package(Threads REQUIRED)
  target_link_libraries(egomap PUBLIC Threads::Threads)
  find_package(meshoptimizer QUIET)
  if(meshoptimizer_FOUND)
    target_link_libraries(egomap PRIVATE meshoptimizer::meshoptimizer)
  else()
    target_compile_definitions(egomap PRIVATE EGOMAP_NO_MESHOPT)
  endif()
  # KHR_draco_mesh_compression (Debian libdraco-dev).
  find_package(draco QUIET)
  if(TARGET draco::draco)
    target_link_libraries(egomap PRIVATE draco::draco)
  else()
    target_compile_definitions(egomap PRIVATE EGOMAP_NO_DRACO)
  endif()
endif()

if(EGOMAP_WERROR)
  set(EGOMAP_WARNINGS -Wall -Wextra -Wpedantic -Werror)
else()
  set(EGOMAP_WARNINGS -Wall -Wextra -Wpedantic)
endif()
set(EGOMAP_WARNINGS ${EGOMAP_WARNINGS} PARENT_SCOPE)
target_compile_options(egomap PRIVATE ${EGOMAP_WARNINGS})
# sqrt without the errno write for a negative argument (nothing reads errno): the only thing it
# changes is that GCC and Clang can then vectorise square roots (sqrtps, WASM f32x4.sqrt). Not
# -ffast-math: every result stays the correctly rounded IEEE one (docs/egocentric-coordinates.md
# "Cost").
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(egomap PRIVATE -fno-math-errno)
endif()

install(TARGETS egomap EXPORT egomapTargets ARCHIVE DESTINATION lib)
install(DIRECTORY include/egomap DESTINATION include)
# The CMake package (egomapConfig.cmake, version file, exported target egomap::egomap). Not for
# the wasm build, whose include folder of links lives in the build tree.
if(NOT EGOMAP_WASM)
  include(${PROJECT_SOURCE_DIR}/cmake/egomapPackage.cmake)
endif()
