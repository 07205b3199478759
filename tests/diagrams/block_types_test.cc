// ProjectBlocks(): every block class of the project is registered, every
// type makes a block from its defaults, and the factories pass the
// parameters on.
#include "roterr/diagrams/block_types.h"

#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/blocks/metric_block.h"
#include "roterr/blocks/mixer.h"
#include "roterr/framework/context.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/zero_order_hold.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {
namespace {

TEST(BlockTypesTest, EveryBlockClassIsRegistered) {
  std::set<std::string> classes;
  const BlockRegistry& r = ProjectBlocks();
  for (int i = 0; i < r.size(); ++i) classes.insert(r.at(i).MakeDefault()->type_name());
  const std::set<std::string> expected = {
      "Adder", "Constant", "Gain", "Integrator", "Logger", "ZeroOrderHold",
      "metric_so3_sin", "metric_quat_half_angle", "metric_rotation_vector",
      "metric_tilt_prioritized_sin", "metric_decomposed_half_angle", "metric_mixed_angle",
      "metric_decomposed_angle", "metric_euler_zyx", "PositionController", "AttitudeCommand",
      "AttitudeController", "Mixer", "SetpointReference", "StepReference",
      "MinimumJerkTrajectory", "RigidBodyQuadrotorPlant", "SimbodyQuadrotorPlant",
      "Saturation", "FirstOrderLag", "DiscreteDelay", "Mux", "Demux", "RandomSource",
      "RotorDrag", "Wind", "StateEstimate"};
  EXPECT_EQ(classes, expected);
  EXPECT_EQ(r.size(), 32);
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
