cmake_minimum_required(VERSION 3.25)
project(roterr_consumer LANGUAGES CXX)
find_package(roterr REQUIRED CONFIG)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE roterr::framework)

# Built on its own by run_consumer.cmake, which expects it to fail: the
# installed package must not make the unprefixed header names resolve.
add_executable(old_names EXCLUDE_FROM_ALL old_names.cc)
target_link_libraries(old_names PRIVATE roterr::roterr)
