roterr_add_library(diagrams
  SOURCES mass_spring_damper.cc cascade.cc paper_experiments.cc
  HEADERS mass_spring_damper.h cascade.h paper_experiments.h
  PUBLIC_DEPS roterr::plants
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
