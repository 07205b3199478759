# roterr_add_library(<name> SOURCES ... HEADERS ... [PUBLIC_DEPS ...]
#                    [PRIVATE_DEPS ...])
# A shared library of one layer (libroterr_<name>.so), with its headers
# installed under include/roterr/<layer>/ (included as
# "roterr/<layer>/<file>.h") and the target exported as roterr::<name>.
# Shared, so that the tool, the Python module, a program of one's own and
# the plugins they load (docs/plugins.md) all use one copy of each layer:
# one block registry, one set of types, whatever loads it.
function(roterr_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;HEADERS;PUBLIC_DEPS;PRIVATE_DEPS"
                        ${ARGN})
  add_library(roterr_${name} SHARED ${ARG_SOURCES})
  add_library(roterr::${name} ALIAS roterr_${name})
  set_target_properties(roterr_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(roterr_${name} PUBLIC
    $<BUILD_INTERFACE:${ROTERR_INCLUDE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(ROTERR_SANITIZE)
    # A sanitized library needs the sanitizer runtimes in whatever links it,
    # including an outside project using the installed package.
    target_link_options(roterr_${name} INTERFACE -fsanitize=address,undefined)
  elseif(ROTERR_SANITIZE_THREAD)
    target_link_options(roterr_${name} INTERFACE -fsanitize=thread)
  endif()
  if(ROTERR_CHECKS)
    # The core's promise checks (undeclared reads, loops through cache
    # entries, parameter types), for this library and whatever links it.
    target_compile_definitions(roterr_${name} PUBLIC ROTERR_CHECKED)
  endif()
  target_link_libraries(roterr_${name} PUBLIC ${ARG_PUBLIC_DEPS}
                        PRIVATE ${ARG_PRIVATE_DEPS} $<BUILD_INTERFACE:roterr_warnings>)
  file(RELATIVE_PATH rel "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}")
  foreach(h ${ARG_HEADERS})
    get_filename_component(sub "${h}" DIRECTORY)
    install(FILES ${h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/roterr/${rel}/${sub})
  endforeach()
  install(TARGETS roterr_${name} EXPORT roterrTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

# Simbody's Debian build keeps its debug checks (no NDEBUG): a translation
# unit that includes Simbody headers with -DNDEBUG sees a different layout of
# SimTK::CacheEntryInfo and crashes in realizeTopology(). Undefine it for
# every Simbody translation unit, after the build type's flags.
function(roterr_simbody_sources)
  set_source_files_properties(${ARGN} PROPERTIES COMPILE_OPTIONS "-UNDEBUG")
endfunction()
