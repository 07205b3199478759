// Sweep files: parsing, expansion, the random generators and their
// distributions, and the errors a bad file gets.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "roterr/diagrams/diagram_spec.h"
#include "roterr/sweep/sweep_spec.h"

namespace roterr {
namespace {

namespace fs = std::filesystem;

const std::string kBase = std::string(ROTERR_SOURCE_DIR) + "/diagrams/paper/exp3_diagonal.json";

// A sweep file with `axes` (and `extra` top-level members) on experiment 3.
std::string Sweep(const std::string& axes, const std::string& extra = "") {
  return R"({"format": "roterr-sweep", "version": 1, "base": ")" + kBase + R"(",)" + extra +
         R"("axes": )" + axes + "}";
}

SweepSpec Load(const std::string& text) { return LoadSweepString(text, "test.json"); }

// The DiagramError's where() and detail of loading `text`.
std::pair<std::string, std::string> ErrorOf(const std::string& text) {
  try {
    Load(text);
  } catch (const DiagramError& e) {
    EXPECT_EQ(e.file(), "test.json");
    return {e.where(), e.detail()};
  }
  ADD_FAILURE() << "loaded: " << text;
  return {};
}

// Kolmogorov-Smirnov distance of `x` from the distribution with CDF `cdf`.
template <typename F>
double KsDistance(std::vector<double> x, F cdf) {
  std::sort(x.begin(), x.end());
  double d = 0;
  const double n = static_cast<double>(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double f = cdf(x[i]);
    d = std::max({d, std::abs(f - i / n), std::abs((i + 1) / n - f)});
  }
  return d;
}

// The rotation angle of a uniform rotation has density (1 - cos t) / pi on
// [0, pi], CDF (t - sin t) / pi.
double AngleCdf(double t) { return (t - std::sin(t)) / M_PI; }

// The 1 % critical value of the KS statistic for n samples.
double Ks1Percent(size_t n) { return 1.63 / std::sqrt(static_cast<double>(n)); }

TEST(UniformQuaternionsTest, RotationAnglesFollowTheHaarDistribution) {
  const auto q = UniformQuaternions(20000, 7);
  std::vector<double> angles;
  Eigen::Vector3d axis_sum = Eigen::Vector3d::Zero();
  for (const auto& x : q) {
    ASSERT_NEAR(x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3], 1.0, 1e-12);
    ASSERT_GE(x[0], 0.0);
    angles.push_back(2 * std::acos(std::min(1.0, x[0])));
    axis_sum += Eigen::Vector3d(x[1], x[2], x[3]).normalized();
  }
  EXPECT_LT(KsDistance(angles, AngleCdf), Ks1Percent(angles.size()));
  // Axes uniform on the sphere: each component's mean is 0 (sd 1/sqrt(3n)).
  EXPECT_LT((axis_sum / q.size()).cwiseAbs().maxCoeff(), 4.0 / std::sqrt(3.0 * q.size()));
}

TEST(UniformQuaternionsTest, TheTestRejectsUniformEulerAngles) {
  // Roll, pitch and yaw each uniform is a popular mistake: not uniform on
  // SO(3). The same test must see it.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-M_PI, M_PI), h(-M_PI / 2, M_PI / 2);
  std::vector<double> angles;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Quaterniond q = Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(h(rng), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitX());
    angles.push_back(2 * std::acos(std::min(1.0, std::abs(q.w()))));
  }
  EXPECT_GT(KsDistance(angles, AngleCdf), Ks1Percent(angles.size()));
}

TEST(UniformQuaternionsTest, SameSeedSameRotationsOtherSeedOthers) {
  EXPECT_EQ(UniformQuaternions(50, 3), UniformQuaternions(50, 3));
  EXPECT_NE(UniformQuaternions(50, 3), UniformQuaternions(50, 4));
}

TEST(RandomNumbersTest, UniformAndNormalHaveTheirMoments) {
  const std::vector<double> u = UniformNumbers(100000, 2.0, 4.0, 1);
  EXPECT_GE(*std::min_element(u.begin(), u.end()), 2.0);
  EXPECT_LT(*std::max_element(u.begin(), u.end()), 4.0);
  EXPECT_NEAR(std::accumulate(u.begin(), u.end(), 0.0) / u.size(), 3.0, 0.01);
  const std::vector<double> n = NormalNumbers(100001, 1.0, 0.5, 1);
  ASSERT_EQ(n.size(), 100001u);
  const double mean = std::accumulate(n.begin(), n.end(), 0.0) / n.size();
  double var = 0;
  for (double x : n) var += (x - mean) * (x - mean);
  var /= n.size() - 1;
  EXPECT_NEAR(mean, 1.0, 0.01);
  EXPECT_NEAR(std::sqrt(var), 0.5, 0.01);
  EXPECT_EQ(UniformNumbers(10, 0, 1, 9), UniformNumbers(10, 0, 1, 9));
}

TEST(TiltYawQuaternionTest, HandValues) {
  const double h = std::sqrt(0.5);
  auto near = [](const std::vector<double>& a, const std::vector<double>& b) {
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(a[i], b[i], 1e-15) << i;
  };
  // 90 deg about x (azimuth 0): (cos 45, sin 45, 0, 0).
  near(TiltYawQuaternion(M_PI / 2, 0, 0), {h, h, 0, 0});
  // 90 deg about y (azimuth 90).
  near(TiltYawQuaternion(M_PI / 2, M_PI / 2, 0), {h, 0, h, 0});
  // A pure yaw of 90 deg.
  near(TiltYawQuaternion(0, 0.3, M_PI / 2), {h, 0, 0, h});
  // Yaw after tilt: Rz(yaw) * Rot(n, tilt), against Eigen.
  const double tilt = 0.7, az = -2.1, yaw = 2.5;
  const Eigen::Quaterniond e =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(az), std::sin(az), 0));
  const double s = e.w() < 0 ? -1 : 1;
  near(TiltYawQuaternion(tilt, az, yaw), {s * e.w(), s * e.x(), s * e.y(), s * e.z()});
  // The tilt is the angle between the body z axis and the world's.
  const Eigen::Vector3d z_B = e.toRotationMatrix().col(2);
  EXPECT_NEAR(std::acos(z_B.z()), tilt, 1e-12);
}

TEST(SweepSpecTest, ProductVariesTheLastAxisFastest) {
  const SweepSpec s = Load(Sweep(R"([
      {"path": "metric.type", "values": ["A", "E"]},
      {"path": "vehicle.mass_kg", "linspace": {"start": 0.5, "stop": 1.0, "count": 3}}])"));
  ASSERT_EQ(s.num_runs, 6);
  EXPECT_EQ(s.AxisColumns(), (std::vector<std::string>{"metric.type", "vehicle.mass_kg"}));
  EXPECT_EQ(s.AxisCells(0), (std::vector<std::string>{"A", "0.5"}));
  EXPECT_EQ(s.AxisCells(1), (std::vector<std::string>{"A", "0.75"}));
  EXPECT_EQ(s.AxisCells(5), (std::vector<std::string>{"E", "1"}));
  const std::vector<DiagramOverride> o = s.Overrides(4);
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(o[0].block, "metric");
  EXPECT_EQ(o[0].key, "type");
  EXPECT_EQ(o[0].value, "\"E\"");
  EXPECT_EQ(o[1].block, "vehicle");
  EXPECT_EQ(o[1].value, "0.75");
}

TEST(SweepSpecTest, ZipPairsValuesAndNeedsEqualLengths) {
  const SweepSpec s = Load(Sweep(R"([
      {"path": "metric.type", "values": ["A", "E", "G"]},
      {"path": "reference.yaw_rad", "values": [0, 1, 2]}])",
                                 R"("combine": "zip",)"));
  ASSERT_EQ(s.num_runs, 3);
  EXPECT_EQ(s.AxisCells(2), (std::vector<std::string>{"G", "2"}));
  const auto [where, detail] = ErrorOf(Sweep(R"([
      {"path": "metric.type", "values": ["A", "E", "G"]},
      {"path": "reference.yaw_rad", "values": [0, 1]}])",
                                             R"("combine": "zip",)"));
  EXPECT_EQ(where, "/axes/1");
  EXPECT_NE(detail.find("one length"), std::string::npos) << detail;
}

TEST(SweepSpecTest, ScaleMultipliesTheBaseValueOfEachPath) {
  const SweepSpec s = Load(Sweep(R"([{"path": ["attitude_controller.kR_per_s2",
      "attitude_controller.kw_per_s"], "name": "gains", "scale": [0.5, 2]}])"));
  ASSERT_EQ(s.num_runs, 2);
  EXPECT_EQ(s.AxisColumns(), (std::vector<std::string>{"gains.scale"}));
  const std::vector<DiagramOverride> o = s.Overrides(0);
  ASSERT_EQ(o.size(), 2u);
  // Experiment 3's gains: kR (120, 120, 30), kw (16, 16, 10).
  EXPECT_EQ(o[0].value, "[60.0,60.0,15.0]");
  EXPECT_EQ(o[1].value, "[8.0,8.0,5.0]");
}

TEST(SweepSpecTest, AttitudeAxesSetQuaternions) {
  const SweepSpec s = Load(Sweep(R"([
      {"path": "plant.initial_R_WB", "tilt_grid": {"tilt_deg": [0, 90], "yaw_deg": [0, 90, 180]}}])"));
  ASSERT_EQ(s.num_runs, 6);
  EXPECT_EQ(s.AxisColumns(),
            (std::vector<std::string>{"plant.initial_R_WB.tilt_deg",
                                      "plant.initial_R_WB.azimuth_deg",
                                      "plant.initial_R_WB.yaw_deg"}));
  EXPECT_EQ(s.AxisCells(4), (std::vector<std::string>{"90", "0", "90"}));
  EXPECT_EQ(s.Overrides(1)[0].value.rfind("{\"quat_wxyz\": [", 0), 0u);
  const SweepSpec r = Load(Sweep(R"([{"path": "plant.initial_R_WB", "so3_uniform": {"count": 5, "seed": 1}}])"));
  EXPECT_EQ(r.num_runs, 5);
  EXPECT_EQ(r.AxisColumns().size(), 4u);
}

TEST(SweepSpecTest, ErrorsNameTheJsonPath) {
  struct Case {
    std::string text, where, words;
  };
  const std::vector<Case> cases = {
      {Sweep(R"([{"path": "metric.type", "values": ["A"], "colour": 1}])"), "/axes/0/colour",
       "unknown key"},
      {Sweep(R"([{"path": "metric.type", "values": ["A", "Q"]}])"), "/axes/0", "value 1 (Q)"},
      {Sweep(R"([{"path": "metrc.type", "values": ["A"]}])"), "/axes/0", "metrc"},
      {Sweep(R"([{"path": "metric", "values": ["A"]}])"), "/axes/0/path", "block.key"},
      {Sweep(R"([{"path": "vehicle.mass_kg", "linspace": {"start": -1, "stop": 1, "count": 3}}])"),
       "/axes/0", "mass_kg"},
      {Sweep(R"([{"path": "vehicle.mass_kg", "uniform": {"low": 1, "high": 2, "count": 3}}])"),
       "/axes/0/uniform", "seed"},
      {Sweep(R"([{"path": "plant.initial_R_WB", "so3_uniform": {"count": 0, "seed": 1}}])"),
       "/axes/0/so3_uniform/count", "integer from 1"},
      {Sweep(R"([{"path": "metric.type", "values": ["A"], "linspace": {}}])"), "/axes/0",
       "not both"},
      {Sweep(R"([{"path": "metric.type", "values": ["A"]}, {"path": "metric.type", "values": ["B"]}])"),
       "/axes/1/path", "already swept"},
      {Sweep("[]"), "/axes", "non-empty"},
      {Sweep(R"([{"path": "metric.type", "values": ["A"]}])", R"("combine": "cross",)"),
       "/combine", "product"},
      {Sweep(R"([{"path": "metric.type", "values": ["A"]}])",
             R"("measures": {"bound_m": -1},)"),
       "/measures/bound_m", "positive"},
      {R"({"format": "roterr-diagram", "version": 1, "base": "x", "axes": []})", "/format",
       "roterr-sweep"},
      {R"({"format": "roterr-sweep", "version": 1, "base": "/nonexistent.json", "axes": []})",
       "/base", "cannot read"},
  };
  for (const Case& c : cases) {
    const auto [where, detail] = ErrorOf(c.text);
    EXPECT_EQ(where, c.where) << c.text << "\n" << detail;
    EXPECT_NE(detail.find(c.words), std::string::npos) << c.text << "\n" << detail;
  }
}

TEST(SweepSpecTest, AVehicleParameterIsSweptThroughTheVehicle) {
  // plant.mass_kg would change the plant only, leaving the controller and
  // mixer on the old vehicle.
  const auto [where, detail] =
      ErrorOf(Sweep(R"([{"path": "plant.mass_kg", "values": [0.5, 0.7]}])"));
  EXPECT_EQ(where, "/axes/0/path");
  EXPECT_NE(detail.find("vehicle.mass_kg"), std::string::npos) << detail;
  // vehicle.mass_kg reaches every block that has a mass.
  const SweepSpec s = Load(Sweep(R"([{"path": "vehicle.mass_kg", "values": [0.5, 0.7]}])"));
  LoadOptions options;
  options.overrides = s.Overrides(1);
  const DiagramSpec d = LoadDiagramString(s.base_text, s.base_file, options);
  int with_mass = 0;
  for (const BlockSpec& b : d.blocks)
    if (b.params.schema().has_field("mass_kg")) {
      EXPECT_EQ(std::get<double>(b.params.Get("mass_kg")), 0.7) << b.name;
      ++with_mass;
    }
  EXPECT_GE(with_mass, 2);  // the attitude command and the plant at least
}

TEST(SweepSpecTest, BaseIsRelativeToTheSweepFile) {
  const fs::path dir = fs::temp_directory_path() / "roterr_sweep_spec_test";
  fs::create_directories(dir / "sub");
  fs::copy_file(kBase, dir / "base.json", fs::copy_options::overwrite_existing);
  std::ofstream(dir / "sub" / "s.json")
      << R"({"format": "roterr-sweep", "version": 1, "base": "../base.json",
            "axes": [{"path": "metric.type", "values": ["A"]}]})";
  const SweepSpec s = LoadSweepFile((dir / "sub" / "s.json").string());
  EXPECT_EQ(fs::path(s.base_file).filename(), "base.json");
  EXPECT_FALSE(s.base_text.empty());
}

TEST(SweepSpecTest, SeveralBasesAreTheFirstAxis) {
  const std::string dir = std::string(ROTERR_SOURCE_DIR) + "/diagrams/tracking/";
  auto sweep = [&](const std::string& bases, const std::string& axes,
                   const std::string& extra = "") {
    return R"({"format": "roterr-sweep", "version": 1, "base": )" + bases + "," + extra +
           R"("axes": )" + axes + "}";
  };
  const std::string two = "[\"" + dir + "circle.json\", \"" + dir + "figure8.json\"]";
  const SweepSpec s = Load(sweep(two, R"([
      {"path": "reference.time_scale", "values": [1, 2, 3]},
      {"path": "metric.type", "values": ["A", "E"]}])"));
  ASSERT_EQ(s.num_runs, 12);
  ASSERT_EQ(s.base_files.size(), 2u);
  EXPECT_EQ(s.AxisColumns(), (std::vector<std::string>{"base", "reference.time_scale", "metric.type"}));
  EXPECT_EQ(s.AxisCells(0)[0], dir + "circle.json");  // as written
  EXPECT_EQ(s.AxisCells(7)[0], dir + "figure8.json");
  EXPECT_EQ(s.BaseIndex(5), 0u);
  EXPECT_EQ(s.BaseIndex(6), 1u);
  EXPECT_EQ(s.FirstRunOfBase(1), 6);
  // The base axis sets nothing: the overrides are the other axes'.
  EXPECT_EQ(s.Overrides(7).size(), 2u);
  // One base as a list is that base, with no axis (so zip works as with a
  // string).
  EXPECT_EQ(Load(sweep("[\"" + dir + "circle.json\"]",
                       R"([{"path": "metric.type", "values": ["A", "B"]}])", R"("combine": "zip",)"))
                .AxisColumns(),
            std::vector<std::string>{"metric.type"});
  // Every value is checked on every base; a block missing in one is named.
  const std::string with_exp3 = "[\"" + dir + "circle.json\", \"" + kBase + "\"]";
  auto [where, detail] =
      ErrorOf(sweep(with_exp3, R"([{"path": "reference.time_scale", "values": [2]}])"));
  EXPECT_EQ(where, "/axes/0");
  EXPECT_NE(detail.find("exp3_diagonal.json"), std::string::npos) << detail;
  EXPECT_NE(detail.find("time_scale"), std::string::npos) << detail;
  std::tie(where, detail) = ErrorOf(sweep("[\"" + dir + "circle.json\", \"" + dir + "circle.json\"]",
                                          R"([{"path": "metric.type", "values": ["A"]}])"));
  EXPECT_EQ(where, "/base/1");
  EXPECT_NE(detail.find("already a base"), std::string::npos) << detail;
  std::tie(where, detail) = ErrorOf(sweep("[\"" + dir + "nope.json\"]",
                                          R"([{"path": "metric.type", "values": ["A"]}])"));
  EXPECT_EQ(where, "/base/0");
  EXPECT_NE(detail.find("cannot read the base diagram"), std::string::npos) << detail;
  std::tie(where, detail) = ErrorOf(sweep("[]", R"([{"path": "metric.type", "values": ["A"]}])"));
  EXPECT_EQ(where, "/base");
  std::tie(where, detail) =
      ErrorOf(sweep(two, R"([{"path": "reference.time_scale", "scale": [1, 2]}])"));
  EXPECT_NE(detail.find("several bases"), std::string::npos) << detail;
}

TEST(FormatDoubleTest, ShortestTextThatReadsBack) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(-0.0), "0");
  EXPECT_EQ(FormatNumber(1e-300), "1e-300");
  const double x = 0.1 + 0.2;
  EXPECT_EQ(std::stod(FormatNumber(x)), x);
}

}  // namespace
}  // namespace roterr
