// A roterr plugin: the soft-yaw metric of soft_yaw_metric.h as block type
// "soft_yaw", with its own parameter yaw_weight. Build it with the
// installed package's roterr_add_plugin (docs/plugins.md):
//
//     find_package(roterr REQUIRED CONFIG)
//     roterr_add_plugin(soft_yaw soft_yaw_plugin.cc)
//
// and fly it where the built-in metrics go:
//
//     roterr --plugin build/soft_yaw.so reproduce --metrics A,E,soft_yaw
#include <memory>

#include "roterr/framework/plugin_api.h"
#include "soft_yaw_metric.h"

using roterr_examples::SoftYawParams;
using roterr_examples::SoftYawRotationVector;

ROTERR_PLUGIN("soft_yaw", "1.0", registry) {
  registry.Add<SoftYawParams>(
      "soft_yaw", "rotation vector with its body-z part scaled by yaw_weight",
      [](const SoftYawParams& p) { return std::make_unique<SoftYawRotationVector>(p); });
}
