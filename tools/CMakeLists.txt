add_executable(roterr main.cc cli_common.cc plot_runner.cc cmd_example.cc
  cmd_reproduce.cc)
target_sources(roterr PRIVATE cmd_metrics.cc)
target_sources(roterr PRIVATE cmd_run.cc cmd_blocks.cc diagram_dirs.cc cmd_sweep.cc
  cmd_view.cc view_writer.cc csv_read.cc sweep_results.cc cmd_linearize.cc)
# Sweeps over MPI ranks when MPI (Debian's OpenMPI) is found; otherwise
# `roterr sweep` runs on threads only and says so under mpirun.
option(ROTERR_WITH_MPI "Build roterr sweep with MPI when MPI is found" ON)
if(ROTERR_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(MPI_CXX_FOUND)
  target_sources(roterr PRIVATE sweep_mpi.cc)
  target_link_libraries(roterr PRIVATE MPI::MPI_CXX)
  message(STATUS "roterr: MPI found (version ${MPI_CXX_VERSION}); roterr sweep runs under mpirun")
else()
  target_sources(roterr PRIVATE sweep_mpi_none.cc)
  message(STATUS "roterr: MPI not found; roterr sweep without MPI (install libopenmpi-dev for it)")
endif()
set(ROTERR_HAVE_MPI ${MPI_CXX_FOUND} PARENT_SCOPE)
target_link_libraries(roterr PRIVATE roterr::diagrams roterr::sweep CLI11::CLI11
                      spdlog::spdlog nlohmann_json::nlohmann_json roterr_warnings)
add_dependencies(roterr roterr_version)
install(TARGETS roterr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The plot scripts (plot_metrics.py, plot_paper.py, plot_sweep.py,
# plot_controllers.py) and the
# metrics' colours and line styles they import (metric_style.py) are
# installed to <prefix>/share/roterr and found relative to the installed
# tool, or in this source folder when run from the build tree
# (tools/plot_runner.cc).
file(RELATIVE_PATH ROTERR_BIN_TO_DATA_DIR "/${CMAKE_INSTALL_BINDIR}"
     "/${CMAKE_INSTALL_DATADIR}/roterr")
install(PROGRAMS plot_metrics.py DESTINATION ${CMAKE_INSTALL_DATADIR}/roterr)
set_source_files_properties(plot_runner.cc PROPERTIES COMPILE_DEFINITIONS
  "ROTERR_SOURCE_TOOLS_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}\";ROTERR_BIN_TO_DATA_DIR=\"${ROTERR_BIN_TO_DATA_DIR}\"")
install(PROGRAMS plot_paper.py plot_sweep.py plot_controllers.py DESTINATION ${CMAKE_INSTALL_DATADIR}/roterr)
install(FILES metric_style.py DESTINATION ${CMAKE_INSTALL_DATADIR}/roterr)
# roterr view's page and the npm libraries it copies (vendor/ when installed).
install(FILES viewer/index.html viewer/viewer.js viewer/viewer.css
        DESTINATION ${CMAKE_INSTALL_DATADIR}/roterr/viewer)
foreach(f three/build/three.min.js three/examples/js/controls/OrbitControls.js
        uplot/dist/uPlot.iife.min.js uplot/dist/uPlot.min.css)
  install(FILES viewer/node_modules/${f} DESTINATION ${CMAKE_INSTALL_DATADIR}/roterr/viewer/vendor
          OPTIONAL)
endforeach()
# `roterr reproduce` loads the paper's experiment files: installed to
# <prefix>/share/roterr/paper (diagrams/CMakeLists.txt), or from the source
# tree when run from the build tree.
set_source_files_properties(diagram_dirs.cc PROPERTIES COMPILE_DEFINITIONS
  "ROTERR_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";ROTERR_BIN_TO_DATA_DIR=\"${ROTERR_BIN_TO_DATA_DIR}\"")
