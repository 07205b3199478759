roterr_add_library(sweep
  SOURCES sweep_spec.cc measures.cc cascade_probe.cc sweep_runner.cc
  HEADERS sweep_spec.h measures.h cascade_probe.h sweep_runner.h
  PUBLIC_DEPS roterr::diagrams
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
find_package(Threads REQUIRED)
target_link_libraries(roterr_sweep PRIVATE Threads::Threads)
target_link_libraries(roterr_roterr INTERFACE roterr::sweep)
