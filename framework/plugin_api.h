#pragma once

// What a roterr plugin is: a shared library that registers block types of
// its own (metrics, controllers, references, plants, anything a diagram
// file names by "type") through one C entry point. `roterr --plugin PATH`,
// ROTERR_PLUGIN_PATH, roterr::LoadPlugin() and roterr.load_plugin() in
// Python load it; docs/plugins.md shows a complete one.
//
//     #include "roterr/framework/plugin_api.h"
//
//     ROTERR_PLUGIN("soft_yaw", "1.0", registry) {
//       registry.Add<SoftYawParams>("soft_yaw", "what it does",
//           [](const SoftYawParams& p) {
//             return std::make_unique<SoftYawRotationVector>(p);
//           });
//     }
//
// The macro defines the entry points below. Build the library with the
// installed package's roterr_add_plugin(NAME SOURCES...), which links it
// against the same roterr libraries the tool uses.

#include <cstdint>

#include "roterr/framework/block_registry.h"
#include "roterr/framework/context.h"
#include "roterr/framework/leaf_system.h"
#include "roterr/framework/parameters.h"
#include "roterr/framework/port.h"

/// The version of the interface between roterr and its plugins: the C entry
/// points below and the C++ types they hand over (BlockRegistry, BlockType,
/// LeafSystem, ParamSchema). A plugin built for another version is refused.
#define ROTERR_PLUGIN_API_VERSION 1

#ifdef ROTERR_CHECKED
#define ROTERR_PLUGIN_BUILD "checked"
#else
#define ROTERR_PLUGIN_BUILD "unchecked"
#endif

namespace roterr {
/// A fingerprint of the layout of the C++ types a plugin shares with roterr
/// (their sizes and alignments): a plugin compiled against headers in which
/// one of them differs (a member added since) would read the other's
/// objects wrongly, so the loader refuses it before calling into it.
constexpr uint64_t PluginAbiFingerprint() {
  const uint64_t parts[] = {sizeof(LeafSystem),   alignof(LeafSystem), sizeof(System),
                            sizeof(BlockType),    sizeof(BlockRegistry), sizeof(BlockParams),
                            sizeof(ParamSchema),  sizeof(ParamField),  sizeof(ParamValue),
                            sizeof(InputPort),    sizeof(OutputPort),  sizeof(OutputCalc),
                            sizeof(LeafContext),  sizeof(PortDeps),    sizeof(std::string)};
  uint64_t h = 1469598103934665603ull;
  for (uint64_t p : parts) h = (h ^ p) * 1099511628211ull;
  return h;
}
}  // namespace roterr

/// Defines a plugin called NAME (a string) at version VERSION (a string),
/// whose registration is the body that follows, with `REGISTRY` a
/// roterr::BlockRegistry& to add the plugin's types to. The body may throw
/// (std::exception): the plugin is then refused, with the message.
#define ROTERR_PLUGIN(NAME, VERSION, REGISTRY)                                 \
  static void RoterrPluginRegisterTypes(::roterr::BlockRegistry& REGISTRY);    \
  extern "C" __attribute__((visibility("default"))) int                        \
  roterr_plugin_api_version() {                                                \
    return ROTERR_PLUGIN_API_VERSION;                                          \
  }                                                                            \
  extern "C" __attribute__((visibility("default"))) const char*                \
  roterr_plugin_build() {                                                      \
    return ROTERR_PLUGIN_BUILD;                                                \
  }                                                                            \
  extern "C" __attribute__((visibility("default"))) uint64_t                   \
  roterr_plugin_abi() {                                                        \
    return ::roterr::PluginAbiFingerprint();                                   \
  }                                                                            \
  extern "C" __attribute__((visibility("default"))) const char*                \
  roterr_plugin_name() {                                                       \
    return NAME;                                                               \
  }                                                                            \
  extern "C" __attribute__((visibility("default"))) const char*                \
  roterr_plugin_version() {                                                    \
    return VERSION;                                                            \
  }                                                                            \
  extern "C" __attribute__((visibility("default"))) int                        \
  roterr_plugin_register(::roterr::BlockRegistry& registry) {                  \
    RoterrPluginRegisterTypes(registry);                                       \
    return ROTERR_PLUGIN_API_VERSION;                                          \
  }                                                                            \
  static void RoterrPluginRegisterTypes(::roterr::BlockRegistry& REGISTRY)
