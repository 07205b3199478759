#include "roterr/framework/parameters.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/framework/context.h"
#include "roterr/framework/primitives/gain.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

enum class Shape { kRound, kSquare };

struct WidgetParams {
  double mass_kg = 1.0;
  int count = 3;
  bool enabled = true;
  Shape shape = Shape::kRound;
  Eigen::Vector3d offset_m = Eigen::Vector3d(1, 2, 3);
  Eigen::Matrix3d inertia_kgm2 = Eigen::Matrix3d::Identity();
  double ratio = 0.5;

  static const ParamSchema& Schema() {
    static const ParamSchema s =
        ParamSchemaBuilder<WidgetParams>("WidgetParams")
            .Real("mass_kg", &WidgetParams::mass_kg, "kg", "mass", Positive())
            .Int("count", &WidgetParams::count, "-", "how many")
            .Bool("enabled", &WidgetParams::enabled, "on or off")
            .Choice("shape", &WidgetParams::shape,
                    {{"round", Shape::kRound}, {"square", Shape::kSquare}},
                    "the shape")
            .Vector("offset_m", &WidgetParams::offset_m, "m", "offset")
            .Matrix("inertia_kgm2", &WidgetParams::inertia_kgm2, "kg m^2",
                    "inertia")
            .Real("ratio", &WidgetParams::ratio, "", "a ratio", InRange(0, 1))
            .Rule([](const WidgetParams& p) {
              if (p.count > 10 && p.enabled)
                throw InputError("WidgetParams: count (" +
                                 std::to_string(p.count) +
                                 ") must be <= 10 while enabled");
            })
            .Build();
    return s;
  }
};

TEST(ParametersTest, SchemaDescribesFieldsWithUnitsAndDefaults) {
  const ParamSchema& s = WidgetParams::Schema();
  ASSERT_EQ(s.fields().size(), 7u);
  EXPECT_EQ(s.field("mass_kg").units, "kg");
  EXPECT_EQ(std::get<double>(s.field("mass_kg").default_value), 1.0);
  EXPECT_EQ(std::get<std::string>(s.field("shape").default_value), "round");
  EXPECT_EQ(s.field("offset_m").rows, 3);
  EXPECT_EQ(KindName(s.field("inertia_kgm2").kind, 3, 3), "matrix(3x3)");
}

TEST(ParametersTest, ValidateNamesFieldAndValue) {
  WidgetParams p;
  p.mass_kg = -0.1;
  try {
    WidgetParams::Schema().Validate(&p);
    FAIL() << "negative mass accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "WidgetParams: mass_kg (-0.1) must be finite and > 0");
  }
  p.mass_kg = std::nan("");
  EXPECT_THROW(WidgetParams::Schema().Validate(&p), InputError);
  p.mass_kg = 1;
  p.ratio = 1.5;
  try {
    WidgetParams::Schema().Validate(&p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "WidgetParams: ratio (1.5) must be in [0, 1]");
  }
  p.ratio = 0.5;
  p.offset_m.y() = INFINITY;
  try {
    WidgetParams::Schema().Validate(&p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "WidgetParams: offset_m ([1, inf, 3]) must be finite");
  }
  p.offset_m.y() = 0;
  p.count = 11;
  EXPECT_THROW(
      {
        try {
          WidgetParams::Schema().Validate(&p);
        } catch (const InputError& e) {
          EXPECT_STREQ(e.what(),
                       "WidgetParams: count (11) must be <= 10 while enabled");
          throw;
        }
      },
      InputError);
}

TEST(ParametersTest, SetConvertsAndChecks) {
  const ParamSchema& s = WidgetParams::Schema();
  WidgetParams p;
  s.Set(&p, "mass_kg", 2);  // an integer is a fine real
  EXPECT_EQ(p.mass_kg, 2.0);
  s.Set(&p, "count", 4.0);  // an integer-valued real is a fine integer
  EXPECT_EQ(p.count, 4);
  s.Set(&p, "shape", std::string("square"));
  EXPECT_EQ(p.shape, Shape::kSquare);
  s.Set(&p, "offset_m", Eigen::VectorXd(Eigen::Vector3d(4, 5, 6)));
  EXPECT_EQ(p.offset_m, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(FormatParamValue(s.Get(&p, "offset_m")), "[4, 5, 6]");

  auto message = [&](const std::string& name, const ParamValue& v) {
    try {
      s.Set(&p, name, v);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message("count", 2.5),
            "WidgetParams: count expects integer, got a real number (2.5)");
  EXPECT_EQ(message("offset_m", Eigen::VectorXd(Eigen::Vector2d(1, 2))),
            "WidgetParams: offset_m expects vector(3), got a vector of size 2 "
            "([1, 2])");
  EXPECT_EQ(message("shape", std::string("oval")),
            "WidgetParams: shape (\"oval\") must be one of: round, square");
  EXPECT_EQ(message("mass_kg", -3.0),
            "WidgetParams: mass_kg (-3) must be finite and > 0");
  EXPECT_EQ(message("colour", 1.0),
            "WidgetParams: no parameter 'colour'; valid parameters are: "
            "mass_kg, count, enabled, shape, offset_m, inertia_kgm2, ratio");
  EXPECT_EQ(message("enabled", 1.0),
            "WidgetParams: enabled expects boolean, got a real number (1)");
  // Nothing was changed by the failed calls.
  EXPECT_EQ(p.mass_kg, 2.0);
  EXPECT_EQ(p.count, 4);
}

// Every error about one field is a ParamError that carries the field's
// name, so a loader locates it without reading the message.
TEST(ParametersTest, FieldErrorsCarryTheFieldByType) {
  const ParamSchema& s = WidgetParams::Schema();
  WidgetParams w;
  auto field_of = [&](const std::string& name, const ParamValue& v) {
    try {
      s.Set(&w, name, v);
    } catch (const ParamError& e) {
      return e.field();
    }
    return std::string("no ParamError");
  };
  EXPECT_EQ(field_of("mass_kg", -1.0), "mass_kg");             // the field's check
  EXPECT_EQ(field_of("count", 1.5), "count");                   // the kind
  EXPECT_EQ(field_of("offset_m", Eigen::VectorXd(2)), "offset_m");  // the size
  EXPECT_EQ(field_of("shape", std::string("oval")), "shape");   // the choices
  w.mass_kg = std::nan("");
  try {
    s.Validate(&w);
    ADD_FAILURE() << "no error";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), "mass_kg");
  }
}

TEST(ParametersTest, ContextParamsArePerContextAndValidated) {
  Gain gain(2, 3.0);
  auto c1 = gain.CreateDefaultContext();
  auto c2 = gain.CreateDefaultContext();
  c1->FixInput(gain.u(), Eigen::Vector2d(1, 2));
  c2->FixInput(gain.u(), Eigen::Vector2d(1, 2));
  c2->leaf(gain).SetParam("k", Eigen::VectorXd(Eigen::Vector2d(-1, 10)));
  EXPECT_EQ(Eigen::Vector2d(gain.y().Eval(*c1)), Eigen::Vector2d(3, 6));
  EXPECT_EQ(Eigen::Vector2d(gain.y().Eval(*c2)), Eigen::Vector2d(-1, 20));
  try {
    c2->leaf(gain).SetParam("k", Eigen::VectorXd(Eigen::Vector2d(NAN, 1)));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("GainParams: k ([nan, 1]) must be finite"));
  }
  // The failed set left the old value.
  EXPECT_EQ(Eigen::Vector2d(gain.y().Eval(*c2)), Eigen::Vector2d(-1, 20));
}

}  // namespace
}  // namespace roterr
