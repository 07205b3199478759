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
