#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/framework/csv_writer.h"
#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/adder.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/integrator.h"
#include "roterr/framework/primitives/logger.h"
#include "roterr/framework/primitives/zero_order_hold.h"
#include "roterr/framework/simulator.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

TEST(PrimitivesTest, ConstantGainAdderTopologyAndValues) {
  DiagramBuilder b;
  b.AddSystem("c", std::make_unique<Constant>(Eigen::Vector3d(1, 2, 3)));
  auto* g = b.AddSystem("g", std::make_unique<Gain>(
                                 3, GainParams{Eigen::Vector3d(2, -1, 0.5)}));
  auto* add = b.AddSystem("sum", std::make_unique<Adder>(std::vector<double>{1, -1}, 3));
  b.Connect("c.y", "g.u");
  b.Connect("g.y", "sum.u0");
  b.Connect("c.y", "sum.u1");
  b.ExportOutput(add->y(), "out");
  auto d = b.Build();
  EXPECT_EQ(g->num_input_ports(), 1);
  EXPECT_EQ(g->u().size(), 3);
  EXPECT_EQ(add->num_input_ports(), 2);
  auto c = d->CreateDefaultContext();
  // (2, -2, 1.5) - (1, 2, 3)
  EXPECT_EQ(Eigen::Vector3d(d->GetOutputPort("out").Eval(*c)),
            Eigen::Vector3d(1, -4, -1.5));
}

TEST(PrimitivesTest, BadConstructionIsRejected) {
  try {
    Gain g(3, GainParams{Eigen::Vector2d(1, 2)});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "GainParams: k ([1, 2]) must have size 1 or 3 (the input's size, "
                           "fixed when the block is built)");
  }
  try {
    Adder a(std::vector<double>{1, 2}, 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "Adder: signs must be +1 or -1, got 2");
  }
  try {
    ZeroOrderHold z(1, 0.0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("period_s (0) must be finite and > 0"));
  }
  EXPECT_THROW(Constant(Eigen::VectorXd::Constant(1, NAN)), InputError);
}

TEST(PrimitivesTest, ZeroOrderHoldSamplesAndHolds) {
  // Hold a ramp (integrator of 1) at 0.1 s.
  DiagramBuilder b;
  b.AddSystem("one", std::make_unique<Constant>(Eigen::VectorXd::Ones(1)));
  b.AddSystem("ramp", std::make_unique<Integrator>(1));
  auto* zoh = b.AddSystem("zoh", std::make_unique<ZeroOrderHold>(1, 0.1));
  b.Connect("one.y", "ramp.u");
  b.Connect("ramp.y", "zoh.u");
  auto d = b.Build();
  Simulator sim(*d);
  sim.AdvanceTo(0.25);
  // Last sample at t = 0.2 held the ramp's value 0.2.
  EXPECT_NEAR(zoh->y().Eval(sim.context())[0], 0.2, 1e-12);
  sim.AdvanceTo(0.3);
  EXPECT_NEAR(zoh->y().Eval(sim.context())[0], 0.3, 1e-12);
}

TEST(PrimitivesTest, LoggerRecordsAndCsvIsFullPrecision) {
  DiagramBuilder b;
  b.AddSystem("c", std::make_unique<Constant>(Eigen::Vector2d(1.0 / 3.0, -2)));
  auto* x = b.AddSystem("x", std::make_unique<Integrator>(2));
  LogChannel ch{"pos", PortType::kVector, 2, {"x", "y"}};
  auto* log = b.AddSystem("log", std::make_unique<Logger>(std::vector<LogChannel>{ch}, 0.5));
  b.Connect("c.y", "x.u");
  b.Connect(x->y(), log->get_input_port(0));
  auto d = b.Build();
  Simulator sim(*d);
  sim.AdvanceTo(1.0);
  const LogData& data = log->log(sim.context());
  ASSERT_EQ(data.num_samples(), 3);
  EXPECT_EQ(log->column_names(), (std::vector<std::string>{"pos.x", "pos.y"}));
  const std::string dir = ::testing::TempDir() + "/roterr_csv";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/log.csv";
  WriteLogCsv(path, *log, data);
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(ss, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "time,pos.x,pos.y");
  EXPECT_EQ(lines[1], "0,0,0");
  // Reading the printed numbers back gives the recorded doubles exactly.
  double t, px, py;
  ASSERT_EQ(std::sscanf(lines[3].c_str(), "%lf,%lf,%lf", &t, &px, &py), 3);
  EXPECT_EQ(t, 1.0);
  EXPECT_EQ(px, data.at(2, 0));
  EXPECT_EQ(py, data.at(2, 1));
  EXPECT_NEAR(px, 1.0 / 3.0, 1e-13);  // 1000 RK4 steps of rounding
  // No temporary file is left beside it.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(PrimitivesTest, CsvWriterReportsUnwritablePathAndLeavesNothing) {
  const std::string dir = ::testing::TempDir() + "/roterr_csv_missing/none";
  try {
    WriteCsv(dir + "/a.csv", {"a"}, {{1.0}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot write '" + dir + "/a.csv': "));
  }
  EXPECT_FALSE(std::filesystem::exists(dir));
}

TEST(PrimitivesTest, LoggerRejectsUnknownChannel) {
  Logger log({{"a", PortType::kVector, 1, {}}, {"b", PortType::kScalar, 1, {}}}, 0.1);
  EXPECT_EQ(log.column_of("b"), 1);
  try {
    log.column_of("c");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "Logger '<Logger>' has no channel 'c'; channels are: a, b");
  }
}

}  // namespace
}  // namespace roterr
