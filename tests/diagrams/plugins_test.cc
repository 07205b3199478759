// Plugins (diagrams/plugins.h, framework/plugin_api.h): the docs' example
// plugin flies the paper's experiments and a sweep exactly as the same
// block linked in statically, and every way a plugin can be wrong is an
// InputError that names the file. Its own executable: loading a plugin
// changes ProjectBlocks() for the rest of the process.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/cascade.h"
#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/paper_diagrams.h"
#include "roterr/diagrams/paper_experiments.h"
#include "roterr/diagrams/plugins.h"
#include "roterr/framework/errors.h"
#include "roterr/sweep/sweep_runner.h"
#include "roterr/sweep/sweep_spec.h"
#include "soft_yaw_metric.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

const std::string kPaperDir = std::string(ROTERR_SOURCE_DIR) + "/diagrams/paper";
const std::string kSoftYaw = std::string(PLUGIN_DIR) + "/soft_yaw.so";
std::string Bad(const std::string& kind) { return std::string(BAD_PLUGIN_DIR) + "/" + kind + ".so"; }

void ExpectSameLog(const CascadeRun& a, const CascadeRun& b) {
  ASSERT_EQ(a.log.times, b.log.times);
  ASSERT_EQ(a.log.values.size(), b.log.values.size());
  for (size_t i = 0; i < a.log.values.size(); ++i)
    ASSERT_EQ(a.log.values[i], b.log.values[i]) << "value " << i;
}

// The message of LoadPlugin(path), which must fail.
std::string LoadError(const std::string& path) {
  const int before = ProjectBlocks().size();
  try {
    LoadPlugin(path);
  } catch (const InputError& e) {
    EXPECT_EQ(ProjectBlocks().size(), before) << "a refused plugin registered types";
    return e.what();
  }
  ADD_FAILURE() << path << " loaded";
  return "";
}

// Tests run in this order (gtest keeps a file's order): the good plugin is
// loaded first, the bad ones after it.
TEST(PluginsTest, TheExamplePluginLoadsAndSaysWhatItIs) {
  const int built_in = ProjectBlocks().size();
  EXPECT_EQ(ProjectBlocks().Find("soft_yaw"), nullptr);
  const PluginInfo& p = LoadPlugin(kSoftYaw);
  EXPECT_EQ(p.name, "soft_yaw");
  EXPECT_EQ(p.version, "1.0");
  EXPECT_EQ(p.path, std::filesystem::canonical(kSoftYaw).string());
  EXPECT_THAT(p.content_hash, MatchesRegex("fnv1a64:[0-9a-f]{16}"));
  EXPECT_EQ(p.types, std::vector<std::string>{"soft_yaw"});
  EXPECT_EQ(ProjectBlocks().size(), built_in + 1);
  ASSERT_NE(ProjectBlocks().Find("soft_yaw"), nullptr);
  EXPECT_EQ(PluginOfType("soft_yaw"), &LoadedPlugins().at(0));
  EXPECT_EQ(PluginOfType("metric_a"), nullptr);
  // Its own parameters, with their documentation.
  const ParamSchema& schema = ProjectBlocks().Get("soft_yaw").schema();
  EXPECT_EQ(schema.struct_name(), "SoftYawParams");
  EXPECT_EQ(schema.field_names(), std::vector<std::string>{"yaw_weight"});
  // Loading it again (by another spelling of its path) does nothing.
  const std::string other = std::string(PLUGIN_DIR) + "/./soft_yaw.so";
  EXPECT_EQ(&LoadPlugin(other), &p);
  EXPECT_EQ(ProjectBlocks().size(), built_in + 1);
  EXPECT_EQ(LoadedPlugins().size(), 1u);

  // The hash is FNV-1a of the file's bytes, computed here independently.
  std::ifstream in(kSoftYaw, std::ios::binary);
  uint64_t h = 1469598103934665603ull;
  for (char c; in.get(c);) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  char hex[40];
  std::snprintf(hex, sizeof hex, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  EXPECT_EQ(p.content_hash, hex);
}

TEST(PluginsTest, ThePluginFliesThePaperExperimentsAsTheStaticBlockDoes) {
  LoadPlugin(kSoftYaw);
  for (int number : {2, 3}) {
    const ExperimentSpec e = PaperExperiments().at(number - 1);
    // The plugin's type from the paper's file, the default yaw_weight 0.2.
    const DiagramSpec spec = LoadPaperDiagram(kPaperDir, e, "soft_yaw", PlantType::kRigidBody);
    EXPECT_EQ(spec.GetBlock("metric").left_out, (std::vector<std::string>{"a_yaw", "d_yaw"}));
    const CascadeRun from_plugin = RunCascadeDiagram(spec);
    // The same class compiled into this test.
    CascadeConfig cfg = PaperConfig(e, MetricId::kE, PlantType::kRigidBody);
    cfg.metric = "soft_yaw";
    cfg.custom_metric = [] {
      return std::make_unique<roterr_examples::SoftYawRotationVector>(
          roterr_examples::SoftYawParams{});
    };
    const CascadeRun linked = RunCascade(cfg);
    ExpectSameLog(from_plugin, linked);
    const RunSummary s = Summarize(e, from_plugin);
    EXPECT_EQ(s.metric_label, "soft_yaw");
    EXPECT_FALSE(s.metric.has_value());
    EXPECT_LT(s.final_position_error_m, 0.01) << e.key;
  }
}

TEST(PluginsTest, ASweepOverThePluginsTypeGivesTheStaticBlocksMeasures) {
  LoadPlugin(kSoftYaw);
  // The same sweep twice: over the plugin's type, and over the same class
  // registered statically in a registry of this test's own.
  BlockRegistry own;
  AddProjectBlocks(&own);
  own.Add<roterr_examples::SoftYawParams>(
      "soft_yaw_static", "the plugin's block, linked in",
      [](const roterr_examples::SoftYawParams& p) {
        return std::make_unique<roterr_examples::SoftYawRotationVector>(p);
      });
  auto text = [](const std::string& type) {
    return R"({"format": "roterr-sweep", "version": 1,
      "base": ")" + kPaperDir + R"(/exp2_yaw_step.json",
      "set": {"plant.type": "rigid_body_quadrotor_plant", "simulation.duration_s": 2,
              "metric.type": ")" + type + R"("},
      "axes": [{"path": "metric.yaw_weight", "values": [0.2, 0.6, 1.0]}]})";
  };
  const SweepSpec plugin = LoadSweepString(text("soft_yaw"), "plugin.json");
  const SweepSpec linked = LoadSweepString(text("soft_yaw_static"), "linked.json", {}, &own);
  SweepRunner a(plugin), b(linked);
  ASSERT_EQ(plugin.num_runs, 3);
  for (int64_t i = 0; i < plugin.num_runs; ++i) {
    const RunMeasures ma = a.Run(i), mb = b.Run(i);
    EXPECT_EQ(a.RowLine(i, ma), b.RowLine(i, mb)) << "run " << i;
    EXPECT_TRUE(ma.converged) << "run " << i;
  }
  // The project's registry, given explicitly, does not know the static one.
  EXPECT_THROW(LoadSweepString(text("soft_yaw_static"), "linked.json"), DiagramError);
}

TEST(PluginsTest, EveryWayAPluginCanBeWrongIsNamed) {
  LoadPlugin(kSoftYaw);
  const std::string missing = std::string(BAD_PLUGIN_DIR) + "/nothing_here.so";
  EXPECT_EQ(LoadError(missing), "plugin '" + missing + "': no such file");

  const std::string text = std::string(BAD_PLUGIN_DIR) + "/not_a_library.so";
  std::ofstream(text) << "not a shared library\n";
  EXPECT_THAT(LoadError(text), HasSubstr("plugin '" + text +
                                         "': not a shared library that can be loaded ("));
  EXPECT_THAT(LoadError(BAD_PLUGIN_DIR), HasSubstr("is a folder, not a plugin file"));

  EXPECT_THAT(LoadError(Bad("no_entry")),
              HasSubstr("no_entry.so': has no roterr_plugin_register and "
                        "roterr_plugin_api_version; is it a roterr plugin?"));
  EXPECT_THAT(LoadError(Bad("api_mismatch")),
              HasSubstr("api_mismatch.so': built for plugin API version 2; this roterr has "
                        "version 1: rebuild the plugin against this roterr"));
  EXPECT_THAT(LoadError(Bad("build_mismatch")), HasSubstr("build_mismatch.so': built against a"));
  EXPECT_THAT(LoadError(Bad("build_mismatch")), HasSubstr("(ROTERR_CHECKS): rebuild the plugin"));
  EXPECT_THAT(LoadError(Bad("abi_mismatch")),
              HasSubstr("abi_mismatch.so': built against roterr headers whose types differ "
                        "from this roterr's (layout fingerprint "));
  EXPECT_THAT(LoadError(Bad("abi_mismatch")), HasSubstr("): rebuild the plugin against this roterr"));
  EXPECT_THAT(LoadError(Bad("builtin_name")),
              HasSubstr("builtin_name.so' (shadow 0.1): block type 'gain' is already a built-in "
                        "type; give the plugin's type another name"));
  EXPECT_THAT(LoadError(Bad("twice_type")),
              HasSubstr("twice_type.so' (soft_yaw_copy 0.1): block type 'soft_yaw' is already "
                        "registered by plugin 'soft_yaw' (" +
                        std::filesystem::canonical(kSoftYaw).string() + ")"));
  EXPECT_THAT(LoadError(Bad("same_name")),
              HasSubstr("same_name.so' (soft_yaw 9.9): a plugin called 'soft_yaw' is already "
                        "loaded, from '"));
  EXPECT_THAT(LoadError(Bad("throws")),
              HasSubstr("throws.so' (throws 0.1): its registration failed: the licence file is "
                        "missing"));
  EXPECT_EQ(ProjectBlocks().Find("half_registered"), nullptr);
  EXPECT_THAT(LoadError(Bad("empty")), HasSubstr("empty.so' (empty 0.1): registered no block type"));
  EXPECT_EQ(LoadedPlugins().size(), 1u);
}

TEST(PluginsTest, APluginPathListsFilesAndFolders) {
  LoadPlugin(kSoftYaw);
  // The folder of the good plugin (already loaded: nothing new), an empty
  // entry, and a missing entry, which is named with the list's source.
  LoadPluginPath(std::string(PLUGIN_DIR) + "::" + kSoftYaw, "ROTERR_PLUGIN_PATH");
  EXPECT_EQ(LoadedPlugins().size(), 1u);
  try {
    LoadPluginPath(kSoftYaw + ":/no/such/folder", "ROTERR_PLUGIN_PATH");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "ROTERR_PLUGIN_PATH: '/no/such/folder' does not exist");
  }
}

}  // namespace
}  // namespace roterr
