# A tiny application that uses an installed egomap through its CMake package (scripts/test.d/60-package.sh).
cmake_minimum_required(VERSION 3.16)
project(egomap_consumer LANGUAGES CXX)
find_package(egomap 0.1 REQUIRED CONFIG)
add_executable(egomap_consumer main.cc)
target_link_libraries(egomap_consumer PRIVATE egomap::egomap)
