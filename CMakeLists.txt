cmake_minimum_required(VERSION 3.25)
project(roterr VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Rotational error metrics for quadrotor control")

# Simbody's headers do not compile as C++20 with GCC 12; stay at C++17.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROTERR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ROTERR_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(ROTERR_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(ROTERR_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
option(ROTERR_BUILD_FUZZ "Build the diagram loader's libFuzzer target (clang)" OFF)
# Checked builds record what each calc reads and throw when it reads an
# input it did not declare; on by default in Debug builds (the debug, asan,
# tsan and fuzz presets), off in Release, where they would cost time.
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  set(ROTERR_CHECKS_DEFAULT ON)
else()
  set(ROTERR_CHECKS_DEFAULT OFF)
endif()
option(ROTERR_CHECKS "Check blocks' declared reads and types at run time" ${ROTERR_CHECKS_DEFAULT})

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Simbody 3.7 REQUIRED CONFIG)
find_package(spdlog REQUIRED CONFIG)
find_package(nlohmann_json 3.11 REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)

if(ROTERR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(ROTERR_SANITIZE_THREAD)
  if(ROTERR_SANITIZE)
    message(FATAL_ERROR "ROTERR_SANITIZE_THREAD and ROTERR_SANITIZE cannot be combined")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

if(ROTERR_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ROTERR_BUILD_FUZZ needs clang's libFuzzer; use the fuzz preset")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings for our own targets only (dependency headers are SYSTEM).
add_library(roterr_warnings INTERFACE)
target_compile_options(roterr_warnings INTERFACE -Wall -Wextra)

# Version and git revision: version.h is rewritten at every build (when its
# text changes), so the revision the tool reports is the one it was built
# from; cmake/write_version.cmake.
# Every project header is included as "roterr/<layer>/<file>.h". The build
# makes that name resolve with one generated include folder whose roterr/
# holds a link to each layer's source folder and to the umbrella header, plus
# the generated version.h. The source root itself is on no include path, so
# "framework/diagram.h" resolves neither here nor from the installed package.
set(ROTERR_INCLUDE_DIR "${PROJECT_BINARY_DIR}/include")
file(MAKE_DIRECTORY "${ROTERR_INCLUDE_DIR}/roterr")
foreach(entry framework blocks plants diagrams sweep tools roterr.h)
  file(CREATE_LINK "${PROJECT_SOURCE_DIR}/${entry}"
       "${ROTERR_INCLUDE_DIR}/roterr/${entry}" SYMBOLIC)
endforeach()
set(ROTERR_VERSION_ARGS -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DOUTPUT=${ROTERR_INCLUDE_DIR}/roterr/version.h -DPROJECT_VERSION=${PROJECT_VERSION}
    -P ${PROJECT_SOURCE_DIR}/cmake/write_version.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${ROTERR_VERSION_ARGS})
add_custom_target(roterr_version ALL
  COMMAND ${CMAKE_COMMAND} ${ROTERR_VERSION_ARGS}
  BYPRODUCTS ${ROTERR_INCLUDE_DIR}/roterr/version.h
  COMMENT "roterr version.h (git revision)")

# The installed tool and libraries find the layers' shared libraries
# relative to themselves, wherever the prefix is; the build tree's
# programs find them through CMake's build RPATH.
file(RELATIVE_PATH ROTERR_BIN_TO_LIB_DIR "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_INSTALL_RPATH "$ORIGIN/${ROTERR_BIN_TO_LIB_DIR}")

include(cmake/RoterrLibrary.cmake)
include(cmake/RoterrPlugin.cmake)

add_subdirectory(framework)
add_subdirectory(blocks)
add_subdirectory(plants)
add_subdirectory(diagrams)
add_subdirectory(sweep)
add_subdirectory(tools)
option(ROTERR_BUILD_PYTHON "Build the Python module when pybind11 is found" ON)
if(ROTERR_BUILD_PYTHON AND NOT ROTERR_SANITIZE AND NOT ROTERR_SANITIZE_THREAD AND NOT ROTERR_BUILD_FUZZ)
  add_subdirectory(python)
endif()

if(ROTERR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROTERR_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# ------------------------------------------------------------------ install
install(EXPORT roterrTargets
        NAMESPACE roterr::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/roterr)
configure_package_config_file(cmake/roterrConfig.cmake.in
  "${PROJECT_BINARY_DIR}/roterrConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/roterr)
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/roterrConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/roterrConfig.cmake"
              "${PROJECT_BINARY_DIR}/roterrConfigVersion.cmake"
              cmake/RoterrPlugin.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/roterr)
install(FILES "${ROTERR_INCLUDE_DIR}/roterr/version.h" roterr.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/roterr)
