roterr_add_library(diagrams
  SOURCES mass_spring_damper.cc
  HEADERS mass_spring_damper.h
  PUBLIC_DEPS roterr::plants
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
