#pragma once

#include <string>
#include <vector>

namespace roterr {

/// One loaded plugin (framework/plugin_api.h): what run.json and sweep.json
/// record of it, so that a result says which code made it.
struct PluginInfo {
  std::string path;     ///< absolute, symbolic links resolved
  std::string name;     ///< ROTERR_PLUGIN's NAME
  std::string version;  ///< ROTERR_PLUGIN's VERSION
  /// "fnv1a64:" and 16 hex digits: FNV-1a (64 bits) of the file's bytes,
  /// the hash the sweep files already use for their own text.
  std::string content_hash;
  std::vector<std::string> types;  ///< the block types it registered
};

/// Loads the plugin at `path` and adds its block types to ProjectBlocks(),
/// so that diagram files, sweeps, `roterr blocks` and the Python module can
/// name them. Loading the same file twice (by its resolved path) does
/// nothing the second time. Throws InputError, naming the file, when the
/// file does not exist, is not a shared library that loads, has no
/// roterr_plugin_register, was built for another plugin API or another
/// kind of build (checked/unchecked), registers no type, registers a type
/// name (or alias) that a built-in type or another plugin already has, or
/// its registration throws; nothing of such a plugin is registered.
///
/// Not thread-safe: load plugins before diagrams are loaded or run on
/// other threads (the tool loads them before any subcommand runs).
const PluginInfo& LoadPlugin(const std::string& path);

/// Loads every plugin named by `value`, a colon-separated list of plugin
/// files or folders (each folder's *.so, in name order), as the
/// ROTERR_PLUGIN_PATH environment variable holds it; empty entries are
/// skipped. `source` names where the list came from in error messages.
void LoadPluginPath(const std::string& value, const std::string& source);

/// The plugins loaded so far, in load order.
const std::vector<PluginInfo>& LoadedPlugins();

/// The plugin that registered block type `type` (a name or alias); nullptr
/// for a built-in type or an unknown name.
const PluginInfo* PluginOfType(const std::string& type);

}  // namespace roterr
