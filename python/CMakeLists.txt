# The Python module `roterr` (pybind11 from Debian): build/release/python/
# holds the package, so PYTHONPATH=build/release/python imports it; it is
# installed to <prefix>/lib/python3/dist-packages/roterr.
# Debian's interpreter (with Debian's NumPy), not another python3 on PATH.
if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "roterr: pybind11 or Python's development files not found; the Python "
                 "module is skipped (install pybind11-dev python3-dev)")
  set(ROTERR_HAVE_PYTHON OFF PARENT_SCOPE)
  return()
endif()
message(STATUS "roterr: Python module for ${Python_EXECUTABLE} (pybind11 ${pybind11_VERSION})")
set(ROTERR_HAVE_PYTHON ON PARENT_SCOPE)
set(ROTERR_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/roterr)
pybind11_add_module(roterr_python MODULE roterr_python.cc python_block.cc)
set_target_properties(roterr_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(roterr_python PRIVATE roterr::sweep roterr_warnings)
add_dependencies(roterr_python roterr_version)
foreach(f __init__.py metrics.py leaf_system.py _core.pyi)
  configure_file(roterr/${f} ${package_dir}/${f} COPYONLY)
endforeach()
file(WRITE ${package_dir}/py.typed "")
set(ROTERR_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "where cmake --install puts the Python package, relative to the prefix")
file(RELATIVE_PATH module_to_lib "/${ROTERR_PYTHON_INSTALL_DIR}/roterr" "/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(roterr_python PROPERTIES INSTALL_RPATH "$ORIGIN/${module_to_lib}")
install(TARGETS roterr_python LIBRARY DESTINATION ${ROTERR_PYTHON_INSTALL_DIR}/roterr)
install(FILES roterr/__init__.py roterr/metrics.py roterr/leaf_system.py roterr/_core.pyi ${package_dir}/py.typed
        DESTINATION ${ROTERR_PYTHON_INSTALL_DIR}/roterr)
