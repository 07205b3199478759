roterr_add_library(diagrams
  SOURCES mass_spring_damper.cc cascade.cc paper_experiments.cc
    block_types.cc diagram_spec.cc diagram_loader.cc paper_diagrams.cc
  HEADERS mass_spring_damper.h cascade.h paper_experiments.h
    block_types.h diagram_spec.h diagram_loader.h paper_diagrams.h
  PUBLIC_DEPS roterr::plants
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
# The paper's experiments and the examples as diagram files, found by
# `roterr reproduce` under <prefix>/share/roterr/paper.
install(DIRECTORY paper examples DESTINATION ${CMAKE_INSTALL_DATADIR}/roterr
        FILES_MATCHING PATTERN "*.json")

# roterr::roterr: every library, for programs that include the umbrella
# header "roterr/roterr.h".
add_library(roterr_roterr INTERFACE)
add_library(roterr::roterr ALIAS roterr_roterr)
set_target_properties(roterr_roterr PROPERTIES EXPORT_NAME roterr)
target_link_libraries(roterr_roterr INTERFACE roterr::diagrams)
install(TARGETS roterr_roterr EXPORT roterrTargets)
