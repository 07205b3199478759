// BlockRegistry and BlockParams with a block type made up for the test.
#include "roterr/framework/block_registry.h"

#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/framework/primitives/gain.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

struct TwiceParams {
  int size = 2;
  double k = 2.0;
  static const ParamSchema& Schema() {
    static const ParamSchema s = ParamSchemaBuilder<TwiceParams>("TwiceParams")
                                     .Int("size", &TwiceParams::size, "-", "size", InRange(1, 9))
                                     .Real("k", &TwiceParams::k, "-", "gain", Positive())
                                     .Build();
    return s;
  }
};

BlockRegistry& Registry() {
  static BlockRegistry r;
  static bool once = [] {
    r.Add<TwiceParams>("twice", "y = k u", [](const TwiceParams& p) {
      return std::make_unique<Gain>(p.size, p.k);
    });
    r.AddAlias("twice", "Twice");
    return true;
  }();
  (void)once;
  return r;
}

TEST(BlockRegistryTest, FindsTypesByNameAndAlias) {
  const BlockRegistry& r = Registry();
  EXPECT_EQ(r.size(), 1);
  EXPECT_EQ(&r.Get("twice"), &r.Get("Twice"));
  EXPECT_EQ(r.Find("thrice"), nullptr);
  EXPECT_EQ(r.type_names(), std::vector<std::string>{"twice"});
  EXPECT_EQ(r.Get("twice").doc, "y = k u");
}

TEST(BlockRegistryTest, UnknownTypeListsTheValidOnes) {
  try {
    Registry().Get("thrice");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "unknown block type 'thrice'; valid types are: twice");
  }
}

TEST(BlockRegistryTest, TakenNamesAreProgrammingErrors) {
  BlockRegistry r;
  auto make = [](const TwiceParams& p) { return std::make_unique<Gain>(p.size, p.k); };
  r.Add<TwiceParams>("a", "", make);
  EXPECT_THROW(r.Add<TwiceParams>("a", "", make), std::logic_error);
  EXPECT_THROW(r.AddAlias("a", "a"), std::logic_error);
  EXPECT_THROW(r.AddAlias("b", "c"), std::logic_error);
}

TEST(BlockRegistryTest, MakesTheBlockFromItsParameters) {
  const BlockType& t = Registry().Get("twice");
  BlockParams p = t.defaults;
  p.Set("size", 3);
  p.Set("k", 0.5);
  const auto block = t.Make(p);
  EXPECT_EQ(block->get_input_port(0).size(), 3);
  EXPECT_EQ(t.MakeDefault()->get_input_port(0).size(), 2);
  // The copy is deep: the defaults did not change.
  EXPECT_EQ(std::get<int>(t.defaults.Get("size")), 2);
  EXPECT_EQ(p.get<TwiceParams>().k, 0.5);
  EXPECT_THROW(p.get<GainParams>(), std::logic_error);
  EXPECT_THROW(t.Make(BlockParams::Of(GainParams{})), std::logic_error);
}

TEST(BlockRegistryTest, ParameterErrorsNameFieldAndValue) {
  BlockParams p = Registry().Get("twice").defaults;
  try {
    p.Set("k", -1.0);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "TwiceParams: k (-1) must be finite and > 0");
  }
  EXPECT_THROW(p.Set("kk", 1.0), InputError);
  EXPECT_FALSE(Registry().Get("twice").IsRotationParam("k"));
}

}  // namespace
}  // namespace roterr
