// Plugins that are wrong in one way each, for plugins_test and
// plugin_cli_test: built once per BAD_<kind> (tests/CMakeLists.txt).
#include <memory>
#include <stdexcept>

#include "roterr/framework/plugin_api.h"
#include "roterr/framework/primitives/gain.h"

namespace {

struct OneParams {
  double k = 1.0;
  static const roterr::ParamSchema& Schema() {
    static const roterr::ParamSchema schema =
        roterr::ParamSchemaBuilder<OneParams>("OneParams").Real("k", &OneParams::k, "", "a gain")
            .Build();
    return schema;
  }
};

[[maybe_unused]] void AddType(roterr::BlockRegistry& registry, const char* name) {
  registry.Add<OneParams>(name, "a gain", [](const OneParams& p) {
    return std::make_unique<roterr::Gain>(1, roterr::GainParams{Eigen::VectorXd::Constant(1, p.k)});
  });
}

}  // namespace

#if defined(BAD_no_entry)
// A shared library, but no roterr entry point.
extern "C" __attribute__((visibility("default"))) int not_a_plugin() { return 1; }
#elif defined(BAD_api_mismatch)
// Built for a plugin API that does not exist yet.
extern "C" __attribute__((visibility("default"))) int roterr_plugin_api_version() {
  return ROTERR_PLUGIN_API_VERSION + 1;
}
extern "C" __attribute__((visibility("default"))) int roterr_plugin_register(
    roterr::BlockRegistry& registry) {
  AddType(registry, "from_the_future");
  return ROTERR_PLUGIN_API_VERSION + 1;
}
#elif defined(BAD_build_mismatch)
// Says it was built against the other kind of roterr (ROTERR_CHECKS).
extern "C" __attribute__((visibility("default"))) int roterr_plugin_api_version() {
  return ROTERR_PLUGIN_API_VERSION;
}
extern "C" __attribute__((visibility("default"))) const char* roterr_plugin_build() {
#ifdef ROTERR_CHECKED
  return "unchecked";
#else
  return "checked";
#endif
}
extern "C" __attribute__((visibility("default"))) int roterr_plugin_register(
    roterr::BlockRegistry& registry) {
  AddType(registry, "other_build");
  return ROTERR_PLUGIN_API_VERSION;
}
#elif defined(BAD_abi_mismatch)
// The right API and build, but headers whose types have another layout (a
// plugin built against an older tree).
extern "C" __attribute__((visibility("default"))) int roterr_plugin_api_version() {
  return ROTERR_PLUGIN_API_VERSION;
}
extern "C" __attribute__((visibility("default"))) const char* roterr_plugin_build() {
  return ROTERR_PLUGIN_BUILD;
}
extern "C" __attribute__((visibility("default"))) uint64_t roterr_plugin_abi() {
  return roterr::PluginAbiFingerprint() + 1;
}
extern "C" __attribute__((visibility("default"))) int roterr_plugin_register(
    roterr::BlockRegistry& registry) {
  AddType(registry, "old_layout");
  return ROTERR_PLUGIN_API_VERSION;
}
#elif defined(BAD_builtin_name)
// A type name the project has already.
ROTERR_PLUGIN("shadow", "0.1", registry) { AddType(registry, "gain"); }
#elif defined(BAD_twice_type)
// The soft_yaw plugin's type name, under another plugin name.
ROTERR_PLUGIN("soft_yaw_copy", "0.1", registry) { AddType(registry, "soft_yaw"); }
#elif defined(BAD_same_name)
// The soft_yaw plugin's name, with a type of its own.
ROTERR_PLUGIN("soft_yaw", "9.9", registry) { AddType(registry, "soft_yaw_9"); }
#elif defined(BAD_throws)
ROTERR_PLUGIN("throws", "0.1", registry) {
  AddType(registry, "half_registered");
  throw std::runtime_error("the licence file is missing");
}
#elif defined(BAD_empty)
ROTERR_PLUGIN("empty", "0.1", registry) { (void)registry; }
#else
#error "define one BAD_<kind>"
#endif
