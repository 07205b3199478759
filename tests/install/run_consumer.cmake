# Installs roterr from ROTERR_BUILD_DIR into a fresh prefix, then, as an
# outside project that does find_package(roterr):
#  1. builds and runs tests/install/consumer (prefixed headers, one library);
#  2. checks that an unprefixed name ("framework/diagram_builder.h") does not
#     resolve from the installed package;
#  3. builds and runs the README's CMakeLists.txt and main.cc exactly as the
#     README shows them (README_FILE), so the snippet cannot rot.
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
foreach(h roterr/roterr.h roterr/version.h roterr/framework/diagram.h
          roterr/diagrams/cascade.h)
  if(NOT EXISTS "${prefix}/include/${h}")
    message(FATAL_ERROR "${h} was not installed under ${prefix}/include")
  endif()
endforeach()
# The umbrella header includes every installed header, so that a header
# added to a layer's HEADERS list cannot be left out of it.
file(READ "${prefix}/include/roterr/roterr.h" umbrella)
file(GLOB_RECURSE installed RELATIVE "${prefix}/include" "${prefix}/include/roterr/*.h")
set(left_out "")
foreach(h ${installed})
  if(h STREQUAL "roterr/roterr.h" OR h STREQUAL "roterr/version.h")
    continue()
  endif()
  string(FIND "${umbrella}" "#include \"${h}\"" at)
  if(at EQUAL -1)
    list(APPEND left_out "${h}")
  endif()
endforeach()
list(LENGTH installed n_installed)
if(n_installed LESS 40)
  message(FATAL_ERROR "only ${n_installed} headers were installed")
endif()
if(left_out)
  message(FATAL_ERROR "roterr.h does not include these installed headers: ${left_out}")
endif()
foreach(old framework blocks plants diagrams roterr/roterr)
  if(EXISTS "${prefix}/include/${old}")
    message(FATAL_ERROR "${prefix}/include/${old} exists: headers belong under include/roterr/<layer>/")
  endif()
endforeach()

# configure_and_build(<source dir> <build dir>)
function(configure_and_build src bin)
  execute_process(COMMAND ${CMAKE_COMMAND} -S "${src}" -B "${bin}" -G Ninja
                          -DCMAKE_PREFIX_PATH=${prefix}
                          -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
                  RESULT_VARIABLE r)
  if(NOT r EQUAL 0)
    message(FATAL_ERROR "configuring ${src} failed: ${r}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build "${bin}" RESULT_VARIABLE r)
  if(NOT r EQUAL 0)
    message(FATAL_ERROR "building ${src} failed: ${r}")
  endif()
endfunction()

# 1. The consumer project.
configure_and_build("${CONSUMER_SOURCE_DIR}" "${WORK_DIR}/build")
execute_process(COMMAND "${WORK_DIR}/build/consumer" RESULT_VARIABLE r
                OUTPUT_VARIABLE out)
message(STATUS "consumer printed: ${out}")
if(NOT r EQUAL 0 OR NOT out MATCHES "x\\(1\\) = 0.36787")
  message(FATAL_ERROR "the consumer did not run correctly (${r}): ${out}")
endif()

# 2. The old, unprefixed names must not compile.
execute_process(COMMAND ${CMAKE_COMMAND} --build "${WORK_DIR}/build"
                        --target old_names
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(r EQUAL 0)
  message(FATAL_ERROR "#include \"framework/diagram_builder.h\" compiled "
                      "against the installed package; only roterr/... may resolve")
endif()
if(NOT "${out}${err}" MATCHES "framework/diagram_builder.h: No such file")
  message(FATAL_ERROR "old_names failed, but not for the missing header:\n${out}${err}")
endif()
message(STATUS "\"framework/diagram_builder.h\" does not resolve, as it should")

# 3. The README's snippets, as pasted. Takes the body of the first fenced
# block of `lang` whose first line starts with `first_line`.
function(readme_block lang first_line out_var)
  doc_block("${README_FILE}" ${lang} "${first_line}" body)
  set(${out_var} "${body}" PARENT_SCOPE)
endfunction()
function(doc_block doc lang first_line out_var)
  file(READ "${doc}" text)
  set(fence "```${lang}\n${first_line}")
  string(FIND "${text}" "${fence}" begin)
  if(begin EQUAL -1)
    message(FATAL_ERROR "${doc} has no ```${lang} block starting with '${first_line}'")
  endif()
  string(LENGTH "```${lang}\n" fence_length)
  math(EXPR begin "${begin} + ${fence_length}")
  string(SUBSTRING "${text}" ${begin} -1 rest)
  string(FIND "${rest}" "\n```" end)
  math(EXPR end "${end} + 1")
  string(SUBSTRING "${rest}" 0 ${end} body)
  set(${out_var} "${body}" PARENT_SCOPE)
endfunction()
readme_block(cmake "# CMakeLists.txt" readme_cmake)
readme_block(cpp "// main.cc" readme_cpp)
file(WRITE "${WORK_DIR}/readme/CMakeLists.txt" "${readme_cmake}")
file(WRITE "${WORK_DIR}/readme/main.cc" "${readme_cpp}")
configure_and_build("${WORK_DIR}/readme" "${WORK_DIR}/readme/build")
execute_process(COMMAND "${WORK_DIR}/readme/build/my_app" RESULT_VARIABLE r
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "the README's program printed:\n${out}")
# Exp. 2 on the rigid-body plant: metric E stays within 0.1 m of the line
# x = 0, metric A leaves it by more than 0.3 m (docs/results.md).
if(NOT r EQUAL 0 OR NOT out MATCHES "A: largest \\|x\\| 0\\.3[0-9]+ m"
   OR NOT out MATCHES "E: largest \\|x\\| 0\\.0[0-9]+ m")
  message(FATAL_ERROR "the README's program did not run correctly (${r}):\n${out}${err}")
endif()

# 4. docs/plugins.md's plugin, built against the installed package from its
# source and CMakeLists.txt as the doc shows them, flown by the installed tool through
# reproduce and a sweep; its runs equal those of the plugin built in the
# source tree and loaded by the build tree's tool, byte for byte.
doc_block("${PLUGINS_DOC}" cmake "# CMakeLists.txt of a plugin" plugin_cmake)
file(WRITE "${WORK_DIR}/plugin/CMakeLists.txt" "${plugin_cmake}")
# The plugin's source as the doc shows it; the metric's header beside it.
doc_block("${PLUGINS_DOC}" cpp "// soft_yaw_plugin.cc" plugin_source)
file(WRITE "${WORK_DIR}/plugin/soft_yaw_plugin.cc" "${plugin_source}")
file(COPY "${EXAMPLES_DIR}/soft_yaw_metric.h" DESTINATION "${WORK_DIR}/plugin")
configure_and_build("${WORK_DIR}/plugin" "${WORK_DIR}/plugin/build")
set(installed_plugin "${WORK_DIR}/plugin/build/soft_yaw.so")
if(NOT EXISTS "${installed_plugin}")
  message(FATAL_ERROR "roterr_add_plugin(soft_yaw ...) made no ${installed_plugin}")
endif()
foreach(side installed tree)
  if(side STREQUAL "installed")
    set(exe "${prefix}/bin/roterr")
    set(lib "${installed_plugin}")
  else()
    set(exe "${ROTERR_EXE}")
    set(lib "${TREE_PLUGIN}")
  endif()
  execute_process(COMMAND "${exe}" --plugin "${lib}" reproduce --metrics E,soft_yaw
                          --plant rigid_body --no-plot --out "${WORK_DIR}/reproduce_${side}"
                  RESULT_VARIABLE r OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT r EQUAL 0)
    message(FATAL_ERROR "${side}: roterr --plugin ${lib} reproduce failed (${r}):\n${err}")
  endif()
  execute_process(COMMAND "${exe}" --plugin "${lib}" sweep "${SWEEP_FILE}" --no-plot
                          --out "${WORK_DIR}/sweep_${side}"
                  RESULT_VARIABLE r OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT r EQUAL 0)
    message(FATAL_ERROR "${side}: roterr --plugin ${lib} sweep failed (${r}):\n${err}")
  endif()
endforeach()
foreach(f reproduce_@/runs/exp2_yaw_step_soft_yaw.csv reproduce_@/runs/exp3_diagonal_soft_yaw.csv
          sweep_@/sweep.csv)
  string(REPLACE "@" "installed" a "${WORK_DIR}/${f}")
  string(REPLACE "@" "tree" b "${WORK_DIR}/${f}")
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${a}" "${b}" RESULT_VARIABLE r)
  if(NOT r EQUAL 0)
    message(FATAL_ERROR "${a} and ${b} differ: the installed plugin flew otherwise")
  endif()
endforeach()
message(STATUS "docs/plugins.md's plugin, built against the installed package, flies as the "
               "source tree's does")
