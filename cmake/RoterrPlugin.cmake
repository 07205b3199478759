# roterr_add_plugin(<name> <sources>...)
# A roterr plugin (docs/plugins.md): a shared library <name>.so that
# `roterr --plugin <name>.so`, ROTERR_PLUGIN_PATH, roterr::LoadPlugin and
# roterr.load_plugin load. Its sources define the entry points with
# ROTERR_PLUGIN(name, version, registry) from roterr/framework/plugin_api.h.
# It links the roterr libraries the tool itself uses (roterr::roterr), so
# its blocks share the tool's framework; its own symbols are hidden, so two
# plugins may hold classes of the same name.
function(roterr_add_plugin name)
  if(NOT ARGN)
    message(FATAL_ERROR "roterr_add_plugin(${name}): name its source files")
  endif()
  add_library(${name} MODULE ${ARGN})
  target_link_libraries(${name} PRIVATE roterr::roterr)
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    CXX_STANDARD 17
    CXX_STANDARD_REQUIRED ON)
endfunction()
