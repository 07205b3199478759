find_package(GTest REQUIRED)
include(GoogleTest)

# roterr_add_test(<name> <sources...> LIBS <libs...>)
function(roterr_add_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest
                        GTest::gtest_main roterr_warnings)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
                       PROPERTIES TIMEOUT 300)
endfunction()

roterr_add_test(framework_test
  framework/parameters_test.cc
  framework/parallel_for_test.cc
  framework/diagram_builder_test.cc
  framework/simulator_test.cc
  framework/context_test.cc
  framework/primitives_test.cc
  framework/dot_export_test.cc
  framework/signal_blocks_test.cc
  framework/contract_test.cc
  framework/block_registry_threads_test.cc
  framework/witness_test.cc
  LIBS roterr::framework)

# Replaces global operator new to count allocations, so it gets its own
# executable.
roterr_add_test(allocation_test framework/allocation_test.cc
  LIBS roterr::diagrams)

roterr_add_test(blocks_test blocks/rotation_metrics_test.cc
  blocks/quadrotor_params_test.cc blocks/mixer_math_test.cc
  blocks/controller_blocks_test.cc
  blocks/trajectories_test.cc
  blocks/firmware_controllers_test.cc
  blocks/metric_block_test.cc
  blocks/environment_test.cc
  LIBS roterr::blocks)

roterr_add_test(plants_test plants/simbody_check_test.cc
  plants/rigid_body_dynamics_test.cc plants/simbody_quadrotor_test.cc
  plants/quadrotor_plant_test.cc plants/ground_test.cc
  LIBS roterr::plants)

roterr_add_test(diagrams_test diagrams/mass_spring_damper_test.cc
  diagrams/paper_findings_test.cc diagrams/log_columns_test.cc
  diagrams/simbody_paths_test.cc
  LIBS roterr::diagrams)

# Linearize and the LQR helpers: closed forms, the plants at hover, the
# paper's cascade per metric.
roterr_add_test(linearize_test framework/linearize_test.cc plants/plant_linearize_test.cc
  diagrams/linearize_cascade_test.cc
  LIBS roterr::diagrams)

# Contexts of one diagram in parallel threads; its own executable, so the
# tsan preset (ThreadSanitizer) can build and run just this.
roterr_add_test(parallel_contexts_test diagrams/parallel_contexts_test.cc
  LIBS roterr::diagrams)

target_sources(blocks_test PRIVATE blocks/quadrotor_params_schema_test.cc)

# Diagrams from JSON: registry, loader and saver, the paper's files.
roterr_add_test(diagram_files_test framework/block_registry_test.cc
  diagrams/block_types_test.cc diagrams/diagram_loader_test.cc
  diagrams/paper_diagrams_test.cc diagrams/custom_metric_test.cc
  diagrams/vehicle_section_test.cc diagrams/caching_test.cc diagrams/param_effect_test.cc
  diagrams/exact_tracking_test.cc diagrams/controller_swap_test.cc
  LIBS roterr::diagrams)
# custom_metric_test flies the docs' example metric (soft_yaw_metric.h).
target_include_directories(diagram_files_test PRIVATE ${PROJECT_SOURCE_DIR}/docs/examples)
target_compile_definitions(diagram_files_test PRIVATE
  ROTERR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/diagram_files")

# Plugins (docs/plugins.md): the docs' example, built as users build it
# (roterr_add_plugin), and one plugin for each way a plugin can be wrong.
set(ROTERR_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugins)
set(ROTERR_TEST_BAD_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/bad_plugins)
roterr_add_plugin(soft_yaw_plugin ${PROJECT_SOURCE_DIR}/docs/examples/soft_yaw_plugin.cc)
target_include_directories(soft_yaw_plugin PRIVATE ${PROJECT_SOURCE_DIR}/docs/examples)
set_target_properties(soft_yaw_plugin PROPERTIES OUTPUT_NAME soft_yaw
                      LIBRARY_OUTPUT_DIRECTORY ${ROTERR_TEST_PLUGIN_DIR})
set(ROTERR_BAD_PLUGINS no_entry api_mismatch build_mismatch abi_mismatch builtin_name twice_type same_name
    throws empty)
foreach(kind ${ROTERR_BAD_PLUGINS})
  roterr_add_plugin(bad_plugin_${kind} plugins/bad_plugin.cc)
  target_compile_definitions(bad_plugin_${kind} PRIVATE BAD_${kind})
  set_target_properties(bad_plugin_${kind} PROPERTIES OUTPUT_NAME ${kind}
                        LIBRARY_OUTPUT_DIRECTORY ${ROTERR_TEST_BAD_PLUGIN_DIR})
  list(APPEND ROTERR_BAD_PLUGIN_TARGETS bad_plugin_${kind})
endforeach()
roterr_add_test(plugins_test diagrams/plugins_test.cc LIBS roterr::sweep)
target_include_directories(plugins_test PRIVATE ${PROJECT_SOURCE_DIR}/docs/examples)
target_compile_definitions(plugins_test PRIVATE
  ROTERR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PLUGIN_DIR="${ROTERR_TEST_PLUGIN_DIR}"
  BAD_PLUGIN_DIR="${ROTERR_TEST_BAD_PLUGIN_DIR}")
add_dependencies(plugins_test soft_yaw_plugin ${ROTERR_BAD_PLUGIN_TARGETS})
# The same through the tool: every command, run.json and sweep.json, shards
# and MPI ranks, and the errors as a user meets them.
add_test(NAME plugin_cli
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/plugin_cli_test.py
          $<TARGET_FILE:roterr> ${ROTERR_TEST_PLUGIN_DIR} ${ROTERR_TEST_BAD_PLUGIN_DIR}
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/plugin_cli "$<BOOL:${ROTERR_HAVE_MPI}>")
set_tests_properties(plugin_cli PROPERTIES TIMEOUT 600)
if(ROTERR_SANITIZE)
  # Its MPI runs: Open MPI's allocations need the slow unwinder to name
  # libmpi for tests/sanitizers/lsan.supp (as for sweep_mpi, below).
  set_tests_properties(plugin_cli PROPERTIES ENVIRONMENT "ASAN_OPTIONS=fast_unwind_on_malloc=0")
endif()

# roterr linearize: docs/analysis.md's commands, outputs and bad inputs.
add_test(NAME linearize_cli
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/linearize_cli_test.py
          $<TARGET_FILE:roterr> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/linearize_cli)
set_tests_properties(linearize_cli PROPERTIES TIMEOUT 300)
# Witness functions through roterr run: the ground block, exact band times.
add_test(NAME witness_cli
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/witness_cli_test.py
          $<TARGET_FILE:roterr> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/witness_cli)
set_tests_properties(witness_cli PROPERTIES TIMEOUT 300)
# docs/analysis.md's pole tables and findings against a fresh linearization.
add_test(NAME analysis_doc
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/update_analysis_doc.py
          --roterr $<TARGET_FILE:roterr> --work ${CMAKE_CURRENT_BINARY_DIR}/analysis_doc --check)
set_tests_properties(analysis_doc PROPERTIES TIMEOUT 300)

# The installed package works from an outside project.
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND}
    -DROTERR_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install/consumer
    -DREADME_FILE=${PROJECT_SOURCE_DIR}/README.md
    -DPLUGINS_DOC=${PROJECT_SOURCE_DIR}/docs/plugins.md
    -DEXAMPLES_DIR=${PROJECT_SOURCE_DIR}/docs/examples
    -DROTERR_EXE=$<TARGET_FILE:roterr>
    -DTREE_PLUGIN=${ROTERR_TEST_PLUGIN_DIR}/soft_yaw.so
    -DSWEEP_FILE=${CMAKE_CURRENT_SOURCE_DIR}/plugins/soft_yaw_sweep.json
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 600)

# The tool's example command runs and writes its files.
add_test(NAME roterr_example
  COMMAND $<TARGET_FILE:roterr> example --out ${CMAKE_CURRENT_BINARY_DIR}/example_out --t-end 2)

# `roterr metrics eval` and `roterr metrics curve`, run as programs.
roterr_add_test(metrics_cli_test tools/cmd_metrics_test.cc)
target_compile_definitions(metrics_cli_test PRIVATE
  ROTERR_EXE="$<TARGET_FILE:roterr>"
  TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/metrics_cli")
add_dependencies(metrics_cli_test roterr)

# `roterr run`, `validate`, `graph` and `blocks`, run as programs.
roterr_add_test(run_cli_test tools/cmd_run_test.cc)
target_compile_definitions(run_cli_test PRIVATE
  ROTERR_EXE="$<TARGET_FILE:roterr>"
  ROTERR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/run_cli")
add_dependencies(run_cli_test roterr)

# `roterr reproduce` end to end on the rigid-body plant, against the
# findings, the C++ path and the files.
roterr_add_test(reproduce_cli_test tools/cmd_reproduce_test.cc LIBS roterr::diagrams)
target_link_libraries(reproduce_cli_test PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(reproduce_cli_test PRIVATE
  ROTERR_EXE="$<TARGET_FILE:roterr>"
  ROTERR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/reproduce_cli")
add_dependencies(reproduce_cli_test roterr)

# Every shipped diagram file against docs/diagram.schema.json (Debian's
# python3-jsonschema), and every command shown in docs/diagrams.md.
add_test(NAME diagram_schema
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/diagrams/diagram_schema_test.py
          ${PROJECT_SOURCE_DIR} $<TARGET_FILE:roterr>)
add_test(NAME diagrams_doc_commands
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/doc_commands_test.py
          ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:roterr>
          ${CMAKE_CURRENT_BINARY_DIR}/diagrams_doc)
# docs/results.md's tables against a fresh `roterr reproduce --report`.
add_test(NAME results_doc
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/results_doc_test.py
          ${PROJECT_SOURCE_DIR} $<TARGET_FILE:roterr> ${CMAKE_CURRENT_BINARY_DIR}/results_doc)
# Ctrl-C while reproduce writes: no temporary files, the folder marked.
add_test(NAME interrupt_reproduce
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/interrupt_test.py
          $<TARGET_FILE:roterr> ${CMAKE_CURRENT_BINARY_DIR}/interrupt)
set_tests_properties(diagram_schema diagrams_doc_commands results_doc interrupt_reproduce
                     PROPERTIES TIMEOUT 600)
# The figures' conventions on small made-up inputs (no roterr run): one
# colour per metric in every plot script and the viewer, coincident curves
# marked, sweep legends and which sweep figures are drawn.
add_test(NAME plot_figures
  COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
          ${CMAKE_CURRENT_SOURCE_DIR}/tools/plot_figures_test.py)

# plant_bench's hand-written baselines fly the framework's trajectories.
add_library(roterr_hand_written STATIC benchmarks/hand_written.cc)
target_link_libraries(roterr_hand_written PUBLIC roterr::diagrams PRIVATE roterr_warnings)
roterr_add_test(hand_written_test benchmarks/hand_written_test.cc LIBS roterr_hand_written)

if(ROTERR_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# The C++ example of docs/ is built and run, so it cannot rot.
add_executable(docs_example_cascade ${PROJECT_SOURCE_DIR}/docs/examples/cascade_by_hand.cc)
target_link_libraries(docs_example_cascade PRIVATE roterr::plants roterr_warnings)
add_test(NAME docs_example_cascade COMMAND docs_example_cascade)
add_executable(docs_example_own_metric ${PROJECT_SOURCE_DIR}/docs/examples/own_metric.cc)
target_link_libraries(docs_example_own_metric PRIVATE roterr::diagrams roterr_warnings)
add_test(NAME docs_example_own_metric
  COMMAND docs_example_own_metric ${PROJECT_SOURCE_DIR}/diagrams/paper)

# Sweeps: sweep files, the measures, the runner.
roterr_add_test(sweep_test sweep/sweep_spec_test.cc sweep/measures_test.cc
  sweep/sweep_runner_test.cc
  LIBS roterr::sweep nlohmann_json::nlohmann_json)
target_compile_definitions(sweep_test PRIVATE
  ROTERR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/sweep")

# `roterr sweep` and `sweep merge`, run as programs.
# The tool's CSV reader is compiled in, to test its cells directly.
roterr_add_test(sweep_cli_test tools/cmd_sweep_test.cc ${PROJECT_SOURCE_DIR}/tools/csv_read.cc
  LIBS roterr::framework)
target_compile_definitions(sweep_cli_test PRIVATE
  ROTERR_EXE="$<TARGET_FILE:roterr>"
  ROTERR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/sweep_cli")
add_dependencies(sweep_cli_test roterr)

# The command outputs the docs show are what the tool prints now.
add_test(NAME doc_outputs
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/update_doc_outputs.py --check
          --source ${PROJECT_SOURCE_DIR} --tool $<TARGET_FILE:roterr>)

# `roterr sweep` against hostile input, one test per class.
roterr_add_test(sweep_input_cli_test tools/cmd_sweep_input_test.cc)
target_compile_definitions(sweep_input_cli_test PRIVATE
  ROTERR_EXE="$<TARGET_FILE:roterr>"
  ROTERR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/sweep_input")
add_dependencies(sweep_input_cli_test roterr)

# `roterr view` on bad folders, logs and options, run as a program.
roterr_add_test(view_cli_test tools/cmd_view_test.cc)
target_compile_definitions(view_cli_test PRIVATE
  ROTERR_EXE="$<TARGET_FILE:roterr>"
  ROTERR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/view_cli")
add_dependencies(view_cli_test roterr)

# The same sweep under mpirun on 2 ranks gives the threaded run's bytes.
if(ROTERR_HAVE_MPI)
  add_test(NAME sweep_mpi
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/sweep_mpi_test.sh $<TARGET_FILE:roterr>
            ${PROJECT_SOURCE_DIR}/diagrams/sweeps/so3_recovery.json
            ${CMAKE_CURRENT_BINARY_DIR}/sweep_mpi)
  set_tests_properties(sweep_mpi PROPERTIES TIMEOUT 600)
  if(ROTERR_SANITIZE)
    # Open MPI's libraries keep no frame pointers: the fast unwinder stops
    # at their first frame, and LeakSanitizer's reports of what MPI_Init
    # keeps would name no library for tests/sanitizers/lsan.supp to match.
    # Runs are some 20 times slower here: 3,000 of them still take long
    # enough to be interrupted midway.
    set_tests_properties(sweep_mpi PROPERTIES ENVIRONMENT
                         "ASAN_OPTIONS=fast_unwind_on_malloc=0;ROTERR_MPI_LONG_RUNS=3000")
  endif()
else()
  message(STATUS "roterr: MPI not found; the sweep_mpi test is skipped")
endif()
# diagrams/tracking/*.json are what scripts/make_tracking_diagrams.py writes.
add_test(NAME tracking_diagrams
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/make_tracking_diagrams.py --check)
# docs/tracking.md's tables and stated findings against a fresh run of
# diagrams/sweeps/tracking_speed.json (352 runs, a few seconds).
add_test(NAME tracking_doc
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/update_tracking_doc.py
          --roterr $<TARGET_FILE:roterr> --check)
set_tests_properties(tracking_doc PROPERTIES TIMEOUT 600)
# docs/controllers.md's tables and findings against fresh runs of
# reproduce --controllers and the two controller sweeps (about 40 s).
add_test(NAME controllers_doc
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/update_controllers_doc.py
          --roterr $<TARGET_FILE:roterr> --check)
set_tests_properties(controllers_doc PROPERTIES TIMEOUT 600)
if(ROTERR_SANITIZE)
  # Its 20,000-run sweep takes some 20 times longer in the sanitizer build.
  set_tests_properties(controllers_doc PROPERTIES TIMEOUT 1800)
endif()
# docs/sweeps.md's yaw-step and gain tables against a fresh run of those
# sweeps (a few seconds; so3_recovery is too long for ctest).
add_test(NAME sweeps_doc
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/update_sweeps_doc.py
          --roterr $<TARGET_FILE:roterr> --check yaw_step gains)
set_tests_properties(sweeps_doc PROPERTIES TIMEOUT 600)
# The realism study's findings against docs/robustness.md (about a minute).
add_test(NAME realism_findings
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/study_realism.py
          --roterr $<TARGET_FILE:roterr> --check)
set_tests_properties(realism_findings PROPERTIES TIMEOUT 900)

# The Python module's pytest suite (when the module is built).
if(ROTERR_HAVE_PYTHON)
  add_test(NAME python_module
    COMMAND ${ROTERR_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ROTERR_EXE=$<TARGET_FILE:roterr>;ROTERR_SOURCE_DIR=${PROJECT_SOURCE_DIR};ROTERR_TEST_PLUGIN=${ROTERR_TEST_PLUGIN_DIR}/soft_yaw.so")
  add_test(NAME python_docs_example
    COMMAND ${ROTERR_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/run_docs_example.py
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/python_docs_example)
  set_tests_properties(python_docs_example PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
else()
  message(STATUS "roterr: no Python module; the python_module test is skipped")
endif()

# roterr view in a real headless browser: Debian's chromium driven by
# playwright-core from npm (tools/viewer/node_modules, npm ci in
# scripts/install-deps.sh), when both are there.
find_program(ROTERR_NODE node)
find_program(ROTERR_CHROMIUM chromium)
if(ROTERR_NODE AND ROTERR_CHROMIUM AND
   EXISTS ${PROJECT_SOURCE_DIR}/tools/viewer/node_modules/playwright-core/package.json)
  add_test(NAME viewer_browser
    COMMAND ${ROTERR_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer/view_test.mjs
            $<TARGET_FILE:roterr> ${CMAKE_CURRENT_BINARY_DIR}/viewer
            ${CMAKE_CURRENT_BINARY_DIR}/viewer_screenshot.png)
  set_tests_properties(viewer_browser PROPERTIES TIMEOUT 300
    ENVIRONMENT "ROTERR_CHROMIUM=${ROTERR_CHROMIUM}")
  # The load benchmark's bad arguments: exit 2 and a message naming them.
  add_test(NAME viewer_bench_errors
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer_bench_errors.sh ${ROTERR_NODE}
            ${PROJECT_SOURCE_DIR}/scripts/viewer_bench.mjs $<TARGET_FILE:roterr>)
else()
  message(STATUS "roterr: node, chromium or tools/viewer/node_modules missing; the "
                 "viewer_browser test is skipped (scripts/install-deps.sh installs them)")
endif()
