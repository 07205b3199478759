# Writes version.h from version.h.in with the current git revision, at
# every build (not only at configure time), and touches the file only when
# its text changes, so nothing rebuilds without need. A working tree with
# uncommitted changes gets "-dirty" after the revision.
#   cmake -DSOURCE_DIR=... -DOUTPUT=... -DPROJECT_VERSION=... -P write_version.cmake
execute_process(
  COMMAND git -C "${SOURCE_DIR}" rev-parse --short=12 HEAD
  OUTPUT_VARIABLE ROTERR_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
  ERROR_QUIET RESULT_VARIABLE result)
if(NOT result EQUAL 0 OR ROTERR_GIT_REVISION STREQUAL "")
  set(ROTERR_GIT_REVISION "unknown")
else()
  execute_process(COMMAND git -C "${SOURCE_DIR}" diff --quiet HEAD --
                  RESULT_VARIABLE dirty ERROR_QUIET)
  if(NOT dirty EQUAL 0)
    string(APPEND ROTERR_GIT_REVISION "-dirty")
  endif()
endif()
configure_file("${SOURCE_DIR}/cmake/version.h.in" "${OUTPUT}" @ONLY)
