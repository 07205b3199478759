add_executable(roterr main.cc cli_common.cc cmd_example.cc)
target_link_libraries(roterr PRIVATE roterr::diagrams CLI11::CLI11
                      spdlog::spdlog roterr_warnings)
install(TARGETS roterr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
