# Benchmarks: built with the project, run by hand (not part of ctest):
#   build/release/tests/benchmarks/framework_bench
find_package(benchmark REQUIRED)
add_executable(framework_bench framework_bench.cc)
target_link_libraries(framework_bench PRIVATE roterr::diagrams
                      benchmark::benchmark roterr_warnings)

add_executable(plant_bench plant_bench.cc)
target_link_libraries(plant_bench PRIVATE roterr::diagrams roterr_hand_written SimTKsimbody
                      benchmark::benchmark roterr_warnings)
roterr_simbody_sources(plant_bench.cc)

# A plugin's block against the same block linked in and a built-in one.
add_executable(plugin_bench plugin_bench.cc)
target_link_libraries(plugin_bench PRIVATE roterr::diagrams benchmark::benchmark roterr_warnings)
target_include_directories(plugin_bench PRIVATE ${PROJECT_SOURCE_DIR}/docs/examples)
target_compile_definitions(plugin_bench PRIVATE
  SOFT_YAW_PLUGIN="${ROTERR_TEST_PLUGIN_DIR}/soft_yaw.so")
add_dependencies(plugin_bench soft_yaw_plugin)
