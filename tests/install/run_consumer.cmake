# Installs roterr from ROTERR_BUILD_DIR into a fresh prefix, then configures,
# builds and runs an outside project that does find_package(roterr).
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${ROTERR_BUILD_DIR}"
                        --prefix "${prefix}"
                RESULT_VARIABLE r OUTPUT_QUIET)
if(NOT r EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${r}")
endif()
if(NOT EXISTS "${prefix}/bin/roterr")
  message(FATAL_ERROR "the roterr tool was not installed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S "${CONSUMER_SOURCE_DIR}"
                        -B "${WORK_DIR}/build" -G Ninja
                        -DCMAKE_PREFIX_PATH=${prefix}
                        -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
                RESULT_VARIABLE r)
if(NOT r EQUAL 0)
  message(FATAL_ERROR "configuring the consumer failed: ${r}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build "${WORK_DIR}/build"
                RESULT_VARIABLE r)
if(NOT r EQUAL 0)
  message(FATAL_ERROR "building the consumer failed: ${r}")
endif()
execute_process(COMMAND "${WORK_DIR}/build/consumer" RESULT_VARIABLE r
                OUTPUT_VARIABLE out)
message(STATUS "consumer printed: ${out}")
if(NOT r EQUAL 0 OR NOT out MATCHES "x\\(1\\) = 0.36787")
  message(FATAL_ERROR "the consumer did not run correctly (${r}): ${out}")
endif()
