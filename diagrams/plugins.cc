#include "roterr/diagrams/plugins.h"

#include <dlfcn.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>

#include "roterr/diagrams/block_types.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/plugin_api.h"

namespace roterr {
namespace {

namespace fs = std::filesystem;

std::vector<PluginInfo>& Plugins() {
  static std::vector<PluginInfo>* plugins = new std::vector<PluginInfo>();
  return *plugins;
}

std::string ContentHash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("plugin '" + path + "': cannot be read");
  uint64_t h = 1469598103934665603ull;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buffer[i]);
      h *= 1099511628211ull;
    }
  }
  char text[40];
  std::snprintf(text, sizeof(text), "fnv1a64:%016" PRIx64, h);
  return text;
}

template <typename F>
F Symbol(void* handle, const char* name) {
  return reinterpret_cast<F>(dlsym(handle, name));
}

}  // namespace

const std::vector<PluginInfo>& LoadedPlugins() { return Plugins(); }

const PluginInfo* PluginOfType(const std::string& type) {
  const BlockType* t = ProjectBlocks().Find(type);
  if (t == nullptr) return nullptr;
  for (const PluginInfo& p : Plugins())
    if (std::find(p.types.begin(), p.types.end(), t->name) != p.types.end()) return &p;
  return nullptr;
}

const PluginInfo& LoadPlugin(const std::string& path) {
  const std::string where = "plugin '" + path + "'";
  std::error_code ec;
  if (path.empty()) throw InputError("plugin: the path is empty");
  if (!fs::exists(path, ec)) throw InputError(where + ": no such file");
  if (fs::is_directory(path, ec))
    throw InputError(where + ": is a folder, not a plugin file (ROTERR_PLUGIN_PATH takes "
                             "folders; --plugin takes files)");
  const std::string resolved = fs::canonical(path, ec).string();
  for (const PluginInfo& p : Plugins())
    if (p.path == resolved) return p;
  const std::string hash = ContentHash(resolved);

  // RTLD_LOCAL: the plugin's own symbols (its blocks' classes) stay its
  // own, so two plugins may use the same class names. Its roterr symbols
  // come from the roterr libraries it was linked with, which the dynamic
  // loader finds already loaded (by their names) and shares.
  void* handle = dlopen(resolved.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* e = dlerror();
    throw InputError(where + ": not a shared library that can be loaded (" +
                     std::string(e ? e : "dlopen failed") + ")");
  }
  // From here on a refused plugin stays mapped but registers nothing: its
  // static objects may have run, and unloading code that may have left
  // pointers behind is not worth the risk.
  using IntFn = int (*)();
  using TextFn = const char* (*)();
  using RegisterFn = int (*)(BlockRegistry&);
  auto register_fn = Symbol<RegisterFn>(handle, "roterr_plugin_register");
  auto api_fn = Symbol<IntFn>(handle, "roterr_plugin_api_version");
  if (register_fn == nullptr || api_fn == nullptr)
    throw InputError(where + ": has no roterr_plugin_register and roterr_plugin_api_version; "
                             "is it a roterr plugin? (a plugin defines them with "
                             "ROTERR_PLUGIN(name, version, registry) from "
                             "roterr/framework/plugin_api.h; docs/plugins.md)");
  const int api = api_fn();
  if (api != ROTERR_PLUGIN_API_VERSION)
    throw InputError(where + ": built for plugin API version " + std::to_string(api) +
                     "; this roterr has version " + std::to_string(ROTERR_PLUGIN_API_VERSION) +
                     ": rebuild the plugin against this roterr");
  auto build_fn = Symbol<TextFn>(handle, "roterr_plugin_build");
  const std::string build = build_fn ? build_fn() : "?";
  if (build != ROTERR_PLUGIN_BUILD)
    throw InputError(where + ": built against a " + build + " roterr; this roterr is " +
                     ROTERR_PLUGIN_BUILD +
                     " (ROTERR_CHECKS): rebuild the plugin against this roterr");
  using AbiFn = uint64_t (*)();
  auto abi_fn = Symbol<AbiFn>(handle, "roterr_plugin_abi");
  if (abi_fn == nullptr || abi_fn() != PluginAbiFingerprint()) {
    char mine[20], theirs[20];
    std::snprintf(mine, sizeof mine, "%016" PRIx64, PluginAbiFingerprint());
    std::snprintf(theirs, sizeof theirs, "%016" PRIx64, abi_fn ? abi_fn() : 0);
    throw InputError(where + ": built against roterr headers whose types differ from this "
                     "roterr's (layout fingerprint " + std::string(abi_fn ? theirs : "none") +
                     ", this roterr " + mine + "): rebuild the plugin against this roterr");
  }
  auto name_fn = Symbol<TextFn>(handle, "roterr_plugin_name");
  auto version_fn = Symbol<TextFn>(handle, "roterr_plugin_version");
  PluginInfo info;
  info.path = resolved;
  info.name = name_fn && name_fn() ? name_fn() : "";
  info.version = version_fn && version_fn() ? version_fn() : "";
  info.content_hash = hash;
  if (info.name.empty()) throw InputError(where + ": its ROTERR_PLUGIN name is empty");
  const std::string named = where + " (" + info.name + " " + info.version + ")";
  for (const PluginInfo& p : Plugins())
    if (p.name == info.name)
      throw InputError(named + ": a plugin called '" + info.name + "' is already loaded, from '" +
                       p.path + "'");

  BlockRegistry staged;
  try {
    register_fn(staged);
  } catch (const std::exception& e) {
    throw InputError(named + ": its registration failed: " + e.what());
  } catch (...) {
    throw InputError(named + ": its registration failed (it threw something that is not a "
                             "std::exception)");
  }
  if (staged.size() == 0) throw InputError(named + ": registered no block type");
  BlockRegistry& all = internal::MutableProjectBlocks();
  for (int i = 0; i < staged.size(); ++i) {
    const BlockType& t = staged.at(i);
    std::vector<std::string> names{t.name};
    names.insert(names.end(), t.aliases.begin(), t.aliases.end());
    for (const std::string& n : names) {
      if (all.Find(n) == nullptr) continue;
      const PluginInfo* owner = PluginOfType(n);
      throw InputError(named + ": block type '" + n + "' is already " +
                       (owner ? "registered by plugin '" + owner->name + "' (" + owner->path + ")"
                              : std::string("a built-in type")) +
                       "; give the plugin's type another name");
    }
    info.types.push_back(t.name);
  }
  all.Adopt(std::move(staged));
  Plugins().push_back(std::move(info));
  return Plugins().back();
}

void LoadPluginPath(const std::string& value, const std::string& source) {
  size_t start = 0;
  while (start <= value.size()) {
    size_t end = value.find(':', start);
    if (end == std::string::npos) end = value.size();
    const std::string entry = value.substr(start, end - start);
    start = end + 1;
    if (entry.empty()) continue;
    std::error_code ec;
    if (fs::is_directory(entry, ec)) {
      std::vector<std::string> files;
      for (const auto& f : fs::directory_iterator(entry, ec))
        if (f.path().extension() == ".so") files.push_back(f.path().string());
      if (ec) throw InputError(source + ": folder '" + entry + "' cannot be read: " + ec.message());
      std::sort(files.begin(), files.end());
      for (const std::string& f : files) LoadPlugin(f);
    } else if (!fs::exists(entry, ec)) {
      throw InputError(source + ": '" + entry + "' does not exist");
    } else {
      LoadPlugin(entry);
    }
  }
}

}  // namespace roterr
