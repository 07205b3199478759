// The "vehicle" section of diagram files: the one description of the
// vehicle, which every block parameter declared to follow it (FromVehicle)
// takes unless the block gives that parameter itself. Before it, mass and inertia were
// typed in three blocks of each paper file and the mixer kept its own
// geometry, so `--set plant.mass_kg=1.0` flew a 1 kg vehicle with a
// 0.665 kg controller without a word.
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/paper_diagrams.h"
#include "roterr/framework/primitives/constant.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

const std::string kExp2 = std::string(ROTERR_SOURCE_DIR) + "/diagrams/paper/exp2_yaw_step.json";

DiagramSpec LoadExp2(const std::vector<std::string>& sets) {
  LoadOptions o;
  for (const auto& s : sets) o.overrides.push_back(DiagramOverride::Parse(s));
  return LoadDiagramFile(kExp2, o);
}

double Param(const DiagramSpec& spec, const std::string& block, const std::string& name) {
  return std::get<double>(spec.GetBlock(block).params.Get(name));
}

TEST(VehicleSectionTest, OneSetChangesEveryBlock) {
  const DiagramSpec spec = LoadExp2({"vehicle.mass_kg=1.0", "vehicle.arm_length_m=0.2"});
  EXPECT_EQ(spec.vehicle.mass_kg, 1.0);
  for (const char* block : {"attitude_command", "mixer", "plant"})
    EXPECT_EQ(Param(spec, block, "mass_kg"), 1.0) << block;
  for (const char* block : {"mixer", "plant"}) {
    EXPECT_EQ(Param(spec, block, "arm_length_m"), 0.2) << block;
    // The rotors moved with the arms.
    const auto P = std::get<Eigen::MatrixXd>(spec.GetBlock(block).params.Get("rotor_positions_m_B"));
    EXPECT_NEAR(P.topRows(2).col(0).norm(), 0.2, 1e-15) << block;
  }
  const auto J = std::get<Eigen::MatrixXd>(
      spec.GetBlock("attitude_controller").params.Get("inertia_kgm2"));
  EXPECT_EQ(J(1, 1), 0.007);  // the file's vehicle section
}

TEST(VehicleSectionTest, ABlockThatGivesAFieldKeepsIt) {
  const DiagramSpec spec = LoadExp2({"vehicle.mass_kg=1.0", "plant.mass_kg=0.9"});
  EXPECT_EQ(Param(spec, "plant", "mass_kg"), 0.9);
  EXPECT_EQ(Param(spec, "attitude_command", "mass_kg"), 1.0);
  const auto& from = spec.GetBlock("plant").from_vehicle;
  EXPECT_EQ(std::find(from.begin(), from.end(), "mass_kg"), from.end());
}

// A user's block with a field that only shares the vehicle's name keeps
// its own value: following the vehicle is declared per field. Before the
// declaration, the loader matched names, and the payload below was
// silently given the vehicle's mass.
struct PayloadParams {
  double mass_kg = 0.2;
  static const ParamSchema& Schema() {
    static const ParamSchema s = ParamSchemaBuilder<PayloadParams>("PayloadParams")
                                     .Real("mass_kg", &PayloadParams::mass_kg, "kg", "payload mass")
                                     .Build();
    return s;
  }
};

TEST(VehicleSectionTest, OnlyFieldsDeclaredToFollowTheVehicleDo) {
  BlockRegistry registry;
  AddProjectBlocks(&registry);
  registry.Add<PayloadParams>("payload", "a payload's mass on a constant output",
                              [](const PayloadParams& p) -> std::unique_ptr<LeafSystem> {
                                return std::make_unique<Constant>(
                                    Eigen::VectorXd::Constant(1, p.mass_kg));
                              });
  LoadOptions o;
  o.registry = &registry;
  o.overrides.push_back(DiagramOverride::Parse("vehicle.mass_kg=1.0"));
  const std::string text = R"({"format": "roterr-diagram", "version": 1,
    "vehicle": {"mass_kg": 0.8},
    "blocks": [{"name": "payload", "type": "payload"},
               {"name": "attitude_command", "type": "attitude_command"}],
    "simulation": {"duration_s": 1}})";
  const DiagramSpec spec = LoadDiagramString(text, "t.json", o);
  EXPECT_EQ(Param(spec, "payload", "mass_kg"), 0.2);
  EXPECT_TRUE(spec.GetBlock("payload").from_vehicle.empty());
  EXPECT_EQ(Param(spec, "attitude_command", "mass_kg"), 1.0);
}

// Every field a shipped type declares to follow the vehicle is a vehicle
// field of the same kind and size, and the plants and the mixer follow all
// of them.
TEST(VehicleSectionTest, DeclaredVehicleFieldsAreVehicleFields) {
  const ParamSchema& vehicle = QuadrotorParams::Schema();
  const BlockRegistry& r = ProjectBlocks();
  int declared = 0;
  for (int i = 0; i < r.size(); ++i) {
    const ParamSchema& s = r.at(i).schema();
    int followed = 0;
    for (const ParamField& f : s.fields()) {
      if (!f.from_vehicle) continue;
      ++declared;
      ++followed;
      ASSERT_TRUE(vehicle.has_field(f.name)) << r.at(i).name << "." << f.name;
      const ParamField& v = vehicle.field(f.name);
      EXPECT_EQ(v.kind, f.kind) << f.name;
      EXPECT_EQ(v.rows, f.rows) << f.name;
      EXPECT_EQ(v.cols, f.cols) << f.name;
    }
    const std::string& name = r.at(i).name;
    if (name == "mixer" || name.find("quadrotor_plant") != std::string::npos)
      EXPECT_EQ(followed, static_cast<int>(vehicle.fields().size())) << name;
  }
  EXPECT_GE(declared, 3 * static_cast<int>(vehicle.fields().size()) + 3);
}

TEST(VehicleSectionTest, AHeavierVehicleStillConvergesWithinACentimetre) {
  const auto experiments = PaperExperiments();
  const ExperimentSpec& exp2 = experiments.at(1);
  for (const char* mass : {"vehicle.mass_kg=0.665", "vehicle.mass_kg=1.0"}) {
    const DiagramSpec spec = LoadExp2({mass, "plant.type=rigid_body_quadrotor_plant"});
    const RunSummary s = Summarize(exp2, RunCascadeDiagram(spec));
    EXPECT_LT(s.final_position_error_m, 0.01) << mass;
    EXPECT_LT(s.final_yaw_error_deg, 0.5) << mass;
  }
  // The same mass in the plant alone leaves the controller's 0.665 kg:
  // the hover thrust is short by 0.335 g, which the position loop's P term
  // alone cannot remove (kp 6 in z: about 0.25 m low).
  const DiagramSpec plant_only =
      LoadExp2({"plant.mass_kg=1.0", "plant.type=rigid_body_quadrotor_plant"});
  const RunSummary s = Summarize(exp2, RunCascadeDiagram(plant_only));
  EXPECT_GT(s.final_position_error_m, 0.1);
}

TEST(VehicleSectionTest, SavedFilesKeepTheVehicleOnce) {
  const DiagramSpec spec = LoadExp2({"vehicle.mass_kg=0.8"});
  const std::string text = SaveDiagramJson(spec);
  EXPECT_THAT(text, HasSubstr("\"vehicle\": {"));
  // Only the vehicle section holds the mass, so a --set on the saved file
  // still reaches every block.
  size_t count = 0;
  for (size_t at = text.find("\"mass_kg\""); at != std::string::npos;
       at = text.find("\"mass_kg\"", at + 1))
    ++count;
  EXPECT_EQ(count, 1u);
  LoadOptions o;
  o.overrides.push_back(DiagramOverride::Parse("vehicle.mass_kg=1.2"));
  const DiagramSpec again = LoadDiagramString(text, "saved.json", o);
  for (const char* block : {"attitude_command", "mixer", "plant"})
    EXPECT_EQ(Param(again, block, "mass_kg"), 1.2) << block;
}

TEST(VehicleSectionTest, BadVehicleValuesAreNamed) {
  try {
    LoadExp2({"vehicle.mass_kg=-1"});
    FAIL() << "no error";
  } catch (const DiagramError& e) {
    EXPECT_EQ(e.where(), "--set vehicle.mass_kg=-1");
    EXPECT_THAT(e.what(), HasSubstr("mass_kg (-1) must be finite and > 0"));
  }
  try {
    LoadExp2({"vehicle.mass=1"});
    FAIL() << "no error";
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown key 'mass' of \"vehicle\"; valid keys are: "
                                    "mass_kg, inertia_kgm2"));
  }
}

}  // namespace
}  // namespace roterr
