#include "roterr/blocks/metric_block.h"

#include <cmath>
#include <functional>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "roterr/framework/context.h"
#include "roterr/framework/diagram_builder.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
const double kSqrt2 = std::sqrt(2.0);

// Elementary rotations written out here, independent of the code under test.
Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Eigen::Matrix3d Rz(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

Eigen::Matrix3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  q.normalize();
  return q.toRotationMatrix();
}

// A rotation port carries the 9 entries column-major.
Eigen::VectorXd AsPortValue(const Eigen::Matrix3d& R) {
  return Eigen::Map<const Eigen::VectorXd>(R.data(), 9);
}

std::string Str(const Eigen::MatrixXd& M) {
  std::ostringstream out;
  out << std::setprecision(17)
      << M.format(Eigen::IOFormat(Eigen::FullPrecision, 0, ", ", "; ", "", "",
                                  "[", "]"));
  return out.str();
}

::testing::AssertionResult VecNear(const Eigen::Vector3d& actual,
                                   const Eigen::Vector3d& expected,
                                   double tol) {
  if ((actual - expected).norm() <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "actual " << Str(actual.transpose()) << ", expected "
         << Str(expected.transpose());
}

// The block's output for fixed inputs, through a context of the block alone.
Eigen::Vector3d EvalBlock(const RotationErrorMetric& block, Context& context,
                          const Eigen::Matrix3d& R_WB,
                          const Eigen::Matrix3d& R_WD) {
  context.FixInput(block.R_WB_input(), AsPortValue(R_WB));
  context.FixInput(block.R_WD_input(), AsPortValue(R_WD));
  return block.e_R_B_output().Eval(context);
}

TEST(MetricBlockTest, TopologyAndNamesOfEveryMetric) {
  const std::vector<std::string> expected_types = {
      "metric_so3_sin",
      "metric_quat_half_angle",
      "metric_rotation_vector",
      "metric_tilt_prioritized_sin",
      "metric_decomposed_half_angle",
      "metric_mixed_angle",
      "metric_decomposed_angle",
      "metric_euler_zyx"};
  EXPECT_EQ(MetricBlockTypeNames(), expected_types);
  for (std::size_t i = 0; i < kAllMetricIds.size(); ++i) {
    const MetricId id = kAllMetricIds[i];
    SCOPED_TRACE(expected_types[i]);
    RotationErrorMetric block(id);
    EXPECT_EQ(block.metric_id(), id);
    EXPECT_EQ(block.type_name(), expected_types[i]);
    EXPECT_EQ(MetricBlockTypeName(id), expected_types[i]);

    ASSERT_EQ(block.num_input_ports(), 2);
    EXPECT_EQ(block.input_port_names(),
              (std::vector<std::string>{"R_WB", "R_WD"}));
    EXPECT_EQ(&block.R_WB_input(), &block.GetInputPort("R_WB"));
    EXPECT_EQ(&block.R_WD_input(), &block.GetInputPort("R_WD"));
    for (const InputPort* in : {&block.R_WB_input(), &block.R_WD_input()}) {
      EXPECT_EQ(in->type(), PortType::kRotation);
      EXPECT_EQ(in->size(), 9);
      EXPECT_FALSE(in->has_default());
    }

    ASSERT_EQ(block.num_output_ports(), 1);
    const OutputPort& out = block.e_R_B_output();
    EXPECT_EQ(out.name(), "e_R_B");
    EXPECT_EQ(out.type(), PortType::kVector);
    EXPECT_EQ(out.size(), 3);
    EXPECT_EQ(out.component_names(), (std::vector<std::string>{"x", "y", "z"}));
    EXPECT_TRUE(out.deps().all);  // direct feedthrough of both inputs

    EXPECT_EQ(block.num_continuous_states(), 0);
    EXPECT_EQ(block.num_discrete_states(), 0);
    ASSERT_NE(block.param_schema(), nullptr);
    EXPECT_EQ(block.param_schema()->field_names(),
              (std::vector<std::string>{"a_yaw", "d_yaw"}));
  }
}

TEST(MetricBlockTest, ParameterSchemaDefaults) {
  const ParamSchema& s = MetricParams::Schema();
  EXPECT_EQ(s.struct_name(), "MetricParams");
  EXPECT_EQ(std::get<double>(s.field("a_yaw").default_value), 0.5);
  EXPECT_EQ(s.field("a_yaw").kind, ParamKind::kReal);
  EXPECT_EQ(std::get<std::string>(s.field("d_yaw").default_value), "sin");
  EXPECT_EQ(s.field("d_yaw").kind, ParamKind::kChoice);
  EXPECT_EQ(s.field("d_yaw").choices,
            (std::vector<std::string>{"none", "sin"}));
}

// 90 deg roll error about body x, through a diagram whose inputs are
// exported: every metric gives a vector along +x with its own scaling.
TEST(MetricBlockTest, GoldenRoll90ThroughDiagram) {
  struct Golden {
    const char* letter;
    double x;
  };
  const Golden golden[] = {
      {"A", 1.0},        // sin(90 deg)
      {"B", kSqrt2},     // 2 sin(45 deg)
      {"C", kPi / 2},    // the angle
      {"D", 1.0},        // sin(90 deg), no yaw error
      {"E", kSqrt2},     // 2 sin(45 deg)
      {"F", kPi / 2},    // 0.5 * angle + 0.5 * tilt angle
      {"G", kPi / 2},    // the tilt angle
      {"ZYX", kPi / 2},  // roll difference
  };
  for (const Golden& g : golden) {
    SCOPED_TRACE(g.letter);
    DiagramBuilder b;
    auto* m = b.AddSystem("metric", MakeMetricBlock(g.letter));
    b.ExportInput(m->R_WB_input(), "R_WB");
    b.ExportInput(m->R_WD_input(), "R_WD");
    b.ExportOutput(m->e_R_B_output(), "e_R_B");
    auto d = b.Build();
    auto c = d->CreateDefaultContext();
    c->FixInput(d->GetInputPort("R_WB"), AsPortValue(Rx(kPi / 2)));
    c->FixInput(d->GetInputPort("R_WD"),
                AsPortValue(Eigen::Matrix3d::Identity()));
    const Eigen::Vector3d e = d->GetOutputPort("e_R_B").Eval(*c);
    EXPECT_TRUE(VecNear(e, Eigen::Vector3d(g.x, 0, 0), 1e-14));
  }
}

// 90 deg yaw error: the yaw terms, and the parameters read from the context.
TEST(MetricBlockTest, GoldenYaw90AndParametersFromContext) {
  const Eigen::Matrix3d R_WB = Rz(kPi / 2);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  struct Golden {
    MetricId id;
    double z;
  };
  const Golden golden[] = {
      {MetricId::kA, 1.0},     {MetricId::kB, kSqrt2},
      {MetricId::kC, kPi / 2}, {MetricId::kD, 1.0},      // d_yaw = sin
      {MetricId::kE, kSqrt2},  {MetricId::kF, kPi / 4},  // a_yaw = 0.5
      {MetricId::kG, kPi / 2}, {MetricId::kZYX, kPi / 2},
  };
  for (const Golden& g : golden) {
    SCOPED_TRACE(MetricLetter(g.id));
    RotationErrorMetric block(g.id);
    auto c = block.CreateDefaultContext();
    EXPECT_TRUE(VecNear(EvalBlock(block, *c, R_WB, I), g.z * z, 1e-14));
  }

  RotationErrorMetric d(MetricId::kD);
  auto cd = d.CreateDefaultContext();
  cd->leaf(d).SetParam("d_yaw", std::string("none"));  // exactly eq. (17)
  EXPECT_TRUE(VecNear(EvalBlock(d, *cd, R_WB, I), Eigen::Vector3d::Zero(), 0));
  cd->leaf(d).SetParam("d_yaw", std::string("sin"));
  EXPECT_TRUE(VecNear(EvalBlock(d, *cd, R_WB, I), z, 1e-15));

  RotationErrorMetric f(MetricId::kF);
  auto cf = f.CreateDefaultContext();
  cf->leaf(f).SetParam("a_yaw", 1.0);  // F = C
  EXPECT_TRUE(VecNear(EvalBlock(f, *cf, R_WB, I), kPi / 2 * z, 1e-15));
  cf->leaf(f).SetParam("a_yaw", 0.0);  // tilt only
  EXPECT_TRUE(VecNear(EvalBlock(f, *cf, R_WB, I), Eigen::Vector3d::Zero(), 0));

  // The constructor's parameters are the context's defaults.
  RotationErrorMetric f25(MetricId::kF, MetricParams{0.25, DYawTerm::kSin});
  auto c25 = f25.CreateDefaultContext();
  EXPECT_TRUE(VecNear(EvalBlock(f25, *c25, R_WB, I), kPi / 8 * z, 1e-15));
}

// R_e = R_WD^T R_WB, in the body frame: with a desired attitude yawed by
// 90 deg and the vehicle rolled 90 deg about its own x axis beyond that, the
// error is +x. Swapping the inputs gives -x; the world-frame error
// R_WB R_WD^T would point along the world y axis instead.
TEST(MetricBlockTest, ErrorIsInTheBodyFrame) {
  const Eigen::Matrix3d R_WD = Rz(kPi / 2);
  const Eigen::Matrix3d R_WB = R_WD * Rx(kPi / 2);
  for (MetricId id : {MetricId::kA, MetricId::kB, MetricId::kC, MetricId::kD,
                      MetricId::kE, MetricId::kF, MetricId::kG}) {
    SCOPED_TRACE(MetricLetter(id));
    RotationErrorMetric block(id);
    auto c = block.CreateDefaultContext();
    const Eigen::Vector3d e = EvalBlock(block, *c, R_WB, R_WD);
    EXPECT_GT(e.x(), 0.9);
    EXPECT_NEAR(e.y(), 0.0, 1e-14);
    EXPECT_NEAR(e.z(), 0.0, 1e-14);
    const Eigen::Vector3d swapped = EvalBlock(block, *c, R_WD, R_WB);
    EXPECT_TRUE(VecNear(swapped, -e, 1e-14));
  }
}

// Every block equals the plain function, bit for bit, for random rotations
// and random parameters set in the context.
TEST(MetricBlockTest, EqualsPlainFunctionOnRandomInputs) {
  const unsigned seed = 20201124;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (MetricId id : kAllMetricIds) {
    RotationErrorMetric block(id);
    auto c = block.CreateDefaultContext();
    for (int i = 0; i < 200; ++i) {
      const Eigen::Matrix3d R_WB = RandomRotation(rng);
      const Eigen::Matrix3d R_WD = RandomRotation(rng);
      MetricParams p;
      p.a_yaw = unit(rng);
      p.d_yaw = unit(rng) < 0.5 ? DYawTerm::kNone : DYawTerm::kSin;
      c->leaf(block).SetParams(p);
      const Eigen::Vector3d expected = EvalMetric(id, R_WB, R_WD, p.options());
      const Eigen::Vector3d actual = EvalBlock(block, *c, R_WB, R_WD);
      ASSERT_EQ(actual, expected)
          << "metric " << MetricLetter(id) << ", seed " << seed << ", sample "
          << i << ", a_yaw " << p.a_yaw << ", d_yaw "
          << (p.d_yaw == DYawTerm::kSin ? "sin" : "none") << "\nR_WB "
          << Str(R_WB) << "\nR_WD " << Str(R_WD) << "\nactual "
          << Str(actual.transpose()) << "\nexpected "
          << Str(expected.transpose());
    }
  }
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError thrown)";
}

TEST(MetricBlockTest, BadParametersAreRejectedWithTheirValue) {
  EXPECT_EQ(ErrorOf([] {
              MetricParams{1.5, DYawTerm::kSin}.Validate();
            }),
            "MetricParams: a_yaw (1.5) must be in [0, 1]");
  EXPECT_EQ(
      ErrorOf([] {
        RotationErrorMetric m(MetricId::kF, MetricParams{-0.1, DYawTerm::kSin});
      }),
      "MetricParams: a_yaw (-0.1) must be in [0, 1]");
  EXPECT_THAT(ErrorOf([] {
                MetricParams{std::numeric_limits<double>::quiet_NaN(),
                             DYawTerm::kSin}
                    .Validate();
              }),
              HasSubstr("MetricParams: a_yaw (nan) must be in [0, 1]"));
  EXPECT_EQ(ErrorOf([] {
              MetricParams{0.5, static_cast<DYawTerm>(7)}.Validate();
            }),
            "MetricParams: d_yaw (7) must be one of: none, sin");
  EXPECT_THAT(ErrorOf([] { RotationErrorMetric m(static_cast<MetricId>(42)); }),
              HasSubstr("MetricId (42) is not a valid metric id"));

  // Through the context, inside a diagram: the block's path is named and
  // the old value stays.
  DiagramBuilder b;
  auto* m = b.AddSystem("att_err", MakeMetricBlock("F"));
  b.ExportInput(m->R_WB_input(), "R_WB");
  b.ExportInput(m->R_WD_input(), "R_WD");
  auto d = b.Build();
  auto c = d->CreateDefaultContext();
  LeafContext& leaf = c->leaf(*m);
  EXPECT_EQ(ErrorOf([&] { leaf.SetParam("a_yaw", 2.0); }),
            "block 'att_err': MetricParams: a_yaw (2) must be in [0, 1]");
  EXPECT_EQ(std::get<double>(leaf.GetParam("a_yaw")), 0.5);
  EXPECT_EQ(ErrorOf([&] { leaf.SetParam("d_yaw", std::string("cos")); }),
            "block 'att_err': MetricParams: d_yaw (\"cos\") must be one of: "
            "none, sin");
  EXPECT_EQ(std::get<std::string>(leaf.GetParam("d_yaw")), "sin");
  // (The framework names the block for bad values, not for unknown names.)
  EXPECT_THAT(ErrorOf([&] { leaf.SetParam("a_yav", 0.1); }),
              HasSubstr("MetricParams: no parameter 'a_yav'; valid "
                        "parameters are: a_yaw, d_yaw"));
  EXPECT_EQ(ErrorOf([&] {
              leaf.SetParams(MetricParams{3.0, DYawTerm::kNone});
            }),
            "MetricParams: a_yaw (3) must be in [0, 1]");
  EXPECT_EQ(leaf.params<MetricParams>().a_yaw, 0.5);
}

TEST(MetricBlockTest, FactoryAcceptsLetterNameAndTypeName) {
  for (MetricId id : kAllMetricIds) {
    const std::string letter(MetricLetter(id));
    const std::string name(MetricName(id));
    for (const std::string& s : {letter, name, MetricBlockTypeName(id),
                                 std::string("metric_") + name}) {
      EXPECT_EQ(MakeMetricBlock(s)->metric_id(), id) << s;
    }
  }
  EXPECT_EQ(MakeMetricBlock("zyx")->metric_id(), MetricId::kZYX);
  EXPECT_EQ(MakeMetricBlock("SO3_Sin")->metric_id(), MetricId::kA);
  EXPECT_EQ(MakeMetricBlock("METRIC_DECOMPOSED_ANGLE")->metric_id(),
            MetricId::kG);

  auto f = MakeMetricBlock("f", MetricParams{0.25, DYawTerm::kNone});
  auto c = f->CreateDefaultContext();
  EXPECT_EQ(c->leaf(*f).params<MetricParams>().a_yaw, 0.25);
  EXPECT_EQ(c->leaf(*f).params<MetricParams>().d_yaw, DYawTerm::kNone);
  EXPECT_EQ(ErrorOf([] { MakeMetricBlock("F", MetricParams{7.0}); }),
            "MetricParams: a_yaw (7) must be in [0, 1]");
}

TEST(MetricBlockTest, UnknownNameListsValidNames) {
  const std::string msg = ErrorOf([] { MakeMetricBlock("H"); });
  EXPECT_THAT(msg, HasSubstr("MakeMetricBlock: unknown metric 'H'"));
  EXPECT_THAT(
      msg, HasSubstr("A (so3_sin), B (quat_half_angle), C (rotation_vector), "
                     "D (tilt_prioritized_sin), E (decomposed_half_angle), "
                     "F (mixed_angle), G (decomposed_angle), "
                     "ZYX (euler_zyx)"));
  EXPECT_THAT(msg, HasSubstr("metric_<name>"));
  // Near misses are not accepted.
  EXPECT_THAT(ErrorOf([] { MakeMetricBlock(""); }),
              HasSubstr("unknown metric ''"));
  EXPECT_THAT(ErrorOf([] { MakeMetricBlock("metric_A"); }),
              HasSubstr("unknown metric 'metric_A'"));
  EXPECT_THAT(ErrorOf([] { MakeMetricBlock("so3_sin "); }),
              HasSubstr("unknown metric 'so3_sin '"));
}

}  // namespace
}  // namespace roterr
