# The paper's experiment files, built into the library (paper_files.cc):
# PaperConfig() and PaperExperiments() read them, so the experiments are
# defined once, in the files users edit. Editing a file re-runs CMake.
set(ROTERR_PAPER_FILE_CASES "")
foreach(key exp1_direction_change exp2_yaw_step exp3_diagonal)
  set(file "${CMAKE_CURRENT_SOURCE_DIR}/paper/${key}.json")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${file}")
  file(READ "${file}" text)
  string(FIND "${text}" ")roterr_json\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${file} holds the raw-string delimiter )roterr_json\"")
  endif()
  string(APPEND ROTERR_PAPER_FILE_CASES
         "  if (key == \"${key}\") return R\"roterr_json(${text})roterr_json\";\n")
endforeach()
configure_file("${PROJECT_SOURCE_DIR}/cmake/paper_files.cc.in"
               "${CMAKE_CURRENT_BINARY_DIR}/paper_files.cc" @ONLY)

roterr_add_library(diagrams
  SOURCES mass_spring_damper.cc cascade.cc paper_experiments.cc
    block_types.cc diagram_spec.cc strict_json.cc diagram_loader.cc diagram_saver.cc
    diagram_schema.cc paper_diagrams.cc plugins.cc operating_point.cc
    ${CMAKE_CURRENT_BINARY_DIR}/paper_files.cc
  HEADERS mass_spring_damper.h cascade.h paper_experiments.h
    block_types.h diagram_spec.h diagram_loader.h diagram_schema.h paper_diagrams.h plugins.h
    operating_point.h
  PUBLIC_DEPS roterr::plants
  PRIVATE_DEPS nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# The paper's experiments and the examples as diagram files, found by
# `roterr reproduce` under <prefix>/share/roterr/paper.
install(DIRECTORY paper examples sweeps DESTINATION ${CMAKE_INSTALL_DATADIR}/roterr
        FILES_MATCHING PATTERN "*.json")

# roterr::roterr: every library, for programs that include the umbrella
# header "roterr/roterr.h".
add_library(roterr_roterr INTERFACE)
add_library(roterr::roterr ALIAS roterr_roterr)
set_target_properties(roterr_roterr PROPERTIES EXPORT_NAME roterr)
target_link_libraries(roterr_roterr INTERFACE roterr::diagrams)
# (roterr::sweep is added to it in sweep/CMakeLists.txt.)
install(TARGETS roterr_roterr EXPORT roterrTargets)
