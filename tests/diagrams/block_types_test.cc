// ProjectBlocks(): every block class of the project is registered, every
// type makes a block from its defaults, and the factories pass the
// parameters on.
#include "roterr/diagrams/block_types.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/blocks/metric_block.h"
#include "roterr/blocks/mixer.h"
#include "roterr/framework/context.h"
#include "roterr/framework/type_name.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/zero_order_hold.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {
namespace {

// The block classes are found in the headers, not listed by hand: every
// class of framework/, blocks/ and plants/ that derives from LeafSystem
// (directly or through an abstract base such as QuadrotorPlant) and is
// final must be what some registered type makes, so a new block class
// cannot be left out of the registry (and of diagram files) unnoticed.
std::set<std::string> BlockClassesInTheSource() {
  namespace fs = std::filesystem;
  std::map<std::string, std::string> base_of;  // class -> its public base
  std::set<std::string> final_classes;
  const std::regex decl(R"(class\s+(\w+)\s+(final\s+)?:\s*public\s+(\w+))");
  for (const char* dir : {"framework", "blocks", "plants"})
    for (const auto& e :
         fs::recursive_directory_iterator(std::string(ROTERR_SOURCE_DIR) + "/" + dir)) {
      if (e.path().extension() != ".h") continue;
      std::ifstream in(e.path());
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      for (std::sregex_iterator m(text.begin(), text.end(), decl), end; m != end; ++m) {
        base_of[(*m)[1]] = (*m)[3];
        if ((*m)[2].matched) final_classes.insert((*m)[1]);
      }
    }
  std::set<std::string> blocks;
  for (const std::string& c : final_classes) {
    std::string b = c;
    for (int depth = 0; depth < 8 && base_of.count(b) && b != "LeafSystem"; ++depth) b = base_of[b];
    if (b == "LeafSystem") blocks.insert("roterr::" + c);
  }
  return blocks;
}

TEST(BlockTypesTest, EveryBlockClassIsRegistered) {
  std::set<std::string> made;
  const BlockRegistry& r = ProjectBlocks();
  for (int i = 0; i < r.size(); ++i) {
    const std::unique_ptr<LeafSystem> block = r.at(i).MakeDefault();
    made.insert(TypeName(typeid(*block)));
  }
  const std::set<std::string> in_source = BlockClassesInTheSource();
  EXPECT_GE(in_source.size(), 25u) << "the header scan found too few block classes";
  std::set<std::string> unregistered;
  for (const std::string& c : in_source)
    if (made.count(c) == 0) unregistered.insert(c);
  EXPECT_TRUE(unregistered.empty()) << "block classes no registered type makes: "
                                    << JoinNames(unregistered);
  // And the registry makes nothing that is not a block class of the source.
  for (const std::string& m : made) EXPECT_EQ(in_source.count(m), 1u) << m;
}

TEST(BlockTypesTest, EveryTypeIsDocumentedAndItsDefaultsValidate) {
  const BlockRegistry& r = ProjectBlocks();
  for (int i = 0; i < r.size(); ++i) {
    const BlockType& t = r.at(i);
    SCOPED_TRACE(t.name);
    EXPECT_GT(t.doc.size(), 20u);
    EXPECT_NO_THROW(t.defaults.Validate());
    for (const ParamField& f : t.schema().fields()) {
      EXPECT_FALSE(f.doc.empty()) << f.name;
      // The documented default is the struct's.
      EXPECT_EQ(FormatParamValue(f.default_value), FormatParamValue(t.defaults.Get(f.name)))
          << f.name;
    }
    // The class's own name finds the type too (what `roterr graph` shows).
    EXPECT_EQ(r.Find(t.MakeDefault()->type_name()), &t);
  }
}

// Every port of a project block that carries a physical quantity has a
// unit, so that a connection between different quantities is refused. The
// generic blocks carry whatever they are given and have none; rotations
// (and the metrics' e_R_B, which is in rad for some metrics and
// dimensionless for others) have none either.
TEST(BlockTypesTest, EveryPortOfAProjectBlockThatCarriesAQuantityHasAUnit) {
  const std::set<std::string> generic = {
      "constant", "gain",           "adder", "integrator", "zero_order_hold", "saturation",
      "first_order_lag", "discrete_delay", "mux", "demux", "random_source",   "logger"};
  const std::set<std::string> unitless_names = {"e_R_B"};
  const BlockRegistry& r = ProjectBlocks();
  int with_unit = 0;
  for (int i = 0; i < r.size(); ++i) {
    const BlockType& t = r.at(i);
    SCOPED_TRACE(t.name);
    const auto block = t.MakeDefault();
    std::vector<const PortBase*> ports;
    for (int k = 0; k < block->num_input_ports(); ++k) ports.push_back(&block->get_input_port(k));
    for (int k = 0; k < block->num_output_ports(); ++k) ports.push_back(&block->get_output_port(k));
    for (const PortBase* p : ports) {
      const bool unitless = generic.count(t.name) > 0 || p->type() == PortType::kRotation ||
                            p->type() == PortType::kAbstract ||
                            unitless_names.count(p->name()) > 0;
      if (unitless) {
        EXPECT_EQ(p->unit(), "") << p->name();
      } else {
        EXPECT_NE(p->unit(), "") << p->name();
        ++with_unit;
      }
    }
  }
  EXPECT_GE(with_unit, 50);
  // Names that say their unit agree with it.
  const auto plant = r.Get("rigid_body_quadrotor_plant").MakeDefault();
  EXPECT_EQ(plant->GetInputPort("rotor_thrust_cmd_N").unit(), "N");
  EXPECT_EQ(plant->GetInputPort("external_force_N_W").unit(), "N");
  EXPECT_EQ(plant->GetOutputPort("w_B").unit(), "rad/s");
  EXPECT_EQ(r.Get("attitude_controller").MakeDefault()->GetOutputPort("torque_Nm_B").unit(),
            "N*m");
}

// The rotor command's unit follows the motor model, on the mixer's output
// and on both plants' input: thrusts in N, rotor speeds in rad/s.
TEST(BlockTypesTest, RotorCommandUnitFollowsTheMotorModel) {
  const BlockRegistry& r = ProjectBlocks();
  for (const std::string motors : {"thrust_lag", "rotor_speed"}) {
    SCOPED_TRACE(motors);
    const bool speeds = motors == "rotor_speed";
    for (const std::string mode : {"ideal", "saturated"}) {
      BlockParams mixer = r.Get("mixer").defaults;
      mixer.Set("mode", mode);
      mixer.Set("motor_model", motors);
      const auto m = r.Get("mixer").Make(mixer);
      const OutputPort& cmd = m->get_output_port(0);
      EXPECT_EQ(cmd.name(), speeds ? "rotor_speed_cmd_radps" : "rotor_thrust_cmd_N");
      EXPECT_EQ(cmd.unit(), speeds ? "rad/s" : "N") << mode;
      EXPECT_EQ(m->GetOutputPort("achieved_wrench").unit(), "thrust N, tau N*m");
    }
    for (const char* type : {"rigid_body_quadrotor_plant", "simbody_quadrotor_plant"}) {
      BlockParams plant = r.Get(type).defaults;
      plant.Set("motor_model", motors);
      const auto p = r.Get(type).Make(plant);
      const InputPort& cmd = p->get_input_port(0);
      EXPECT_EQ(cmd.name(), speeds ? "rotor_speed_cmd_radps" : "rotor_thrust_cmd_N") << type;
      EXPECT_EQ(cmd.unit(), speeds ? "rad/s" : "N") << type;
      // The plant's actual thrusts are thrusts whatever its motors.
      EXPECT_EQ(p->GetOutputPort("rotor_thrust_N").unit(), "N") << type;
    }
  }
}

TEST(BlockTypesTest, MetricTypesHaveLetterAliases) {
  const BlockRegistry& r = ProjectBlocks();
  EXPECT_EQ(r.Get("A").name, "metric_so3_sin");
  EXPECT_EQ(r.Get("metric_E").name, "metric_decomposed_half_angle");
  EXPECT_EQ(r.Get("ZYX").name, "metric_euler_zyx");
  for (MetricId id : kAllMetricIds) {
    const auto block = r.Get(std::string(MetricLetter(id))).MakeDefault();
    EXPECT_EQ(static_cast<const RotationErrorMetric&>(*block).metric_id(), id);
  }
}

TEST(BlockTypesTest, FactoriesPassTheParameters) {
  const BlockRegistry& r = ProjectBlocks();
  BlockParams gain = r.Get("gain").defaults;
  gain.Set("size", 3);
  gain.Set("k", Eigen::VectorXd(Eigen::Vector3d(1, 2, 3)));
  const auto g = r.Get("gain").Make(gain);
  EXPECT_EQ(g->get_input_port(0).size(), 3);
  EXPECT_EQ(g->CreateDefaultContext()->leaf_at(0).params<GainParams>().k,
            Eigen::Vector3d(1, 2, 3));

  BlockParams hold = r.Get("zero_order_hold").defaults;
  hold.Set("period_s", 0.02);
  hold.Set("initial_value", Eigen::VectorXd(Eigen::VectorXd::Constant(1, 7.0)));
  const auto h = r.Get("zero_order_hold").Make(hold);
  EXPECT_EQ(static_cast<const ZeroOrderHold&>(*h).period_s(), 0.02);
  EXPECT_EQ(h->CreateDefaultContext()->discrete_state()[0], 7.0);

  BlockParams mixer = r.Get("mixer").defaults;
  mixer.Set("mode", std::string("ideal"));
  EXPECT_EQ(static_cast<const Mixer&>(*r.Get("mixer").Make(mixer)).mode(),
            MixerParams::Mode::kIdeal);

  BlockParams plant = r.Get("rigid_body_quadrotor_plant").defaults;
  plant.Set("initial_p_W", Eigen::VectorXd(Eigen::Vector3d(1, 2, 3)));
  plant.Set("mass_kg", 0.9);
  const auto p = r.Get("rigid_body_quadrotor_plant").Make(plant);
  EXPECT_EQ(static_cast<const QuadrotorPlant&>(*p).params().mass_kg, 0.9);
  const auto c = p->CreateDefaultContext();
  EXPECT_EQ(Eigen::Vector3d(p->get_output_port(0).Eval(*c)), Eigen::Vector3d(1, 2, 3));

  BlockParams adder = r.Get("adder").defaults;
  adder.Set("signs", Eigen::VectorXd(Eigen::Vector3d(1, -1, 1)));
  EXPECT_EQ(r.Get("adder").Make(adder)->num_input_ports(), 3);
}

TEST(BlockTypesTest, ArmsMoveTheRotorsUnlessTheyAreGiven) {
  const BlockType& t = ProjectBlocks().Get("simbody_quadrotor_plant");
  BlockParams p = t.defaults;
  p.Set("arm_length_m", 0.2);
  EXPECT_THROW(p.Validate(), InputError);  // positions still the default arms'
  t.resolve(&p, {"arm_length_m"});
  EXPECT_NO_THROW(p.Validate());
  EXPECT_EQ(p.get<QuadrotorPlantBlockParams>().vehicle.rotor_positions_m_B,
            QuadrotorParams::RotorPositionsFromArms(0.2, 0.88));
  BlockParams q = t.defaults;
  q.Set("arm_length_m", 0.2);
  t.resolve(&q, {"arm_length_m", "rotor_positions_m_B"});
  EXPECT_THROW(q.Validate(), InputError);  // both given and inconsistent
}

TEST(BlockTypesTest, SimbodyAndRigidBodyPlantsShareTheirParameters) {
  const BlockRegistry& r = ProjectBlocks();
  EXPECT_EQ(r.Get("simbody_quadrotor_plant").schema().field_names(),
            r.Get("rigid_body_quadrotor_plant").schema().field_names());
  EXPECT_TRUE(r.Get("simbody_quadrotor_plant").IsRotationParam("initial_R_WB"));
}

}  // namespace
}  // namespace roterr
