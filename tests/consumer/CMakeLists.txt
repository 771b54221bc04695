# A tiny application that uses an installed egomap through its CMake package
# (scripts/test.d/60-package.sh). Warnings are errors: the installed headers must compile cleanly
# in a consumer. EGOMAP_WANTED_VERSION lets the test check the version file refuses a wrong one.
cmake_minimum_required(VERSION 3.16)
project(egomap_consumer LANGUAGES CXX)
set(EGOMAP_WANTED_VERSION 0.1 CACHE STRING "version asked of find_package(egomap)")
find_package(egomap ${EGOMAP_WANTED_VERSION} REQUIRED CONFIG)
add_executable(egomap_consumer main.cc)
target_link_libraries(egomap_consumer PRIVATE egomap::egomap)
target_compile_options(egomap_consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
