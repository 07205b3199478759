// BlockRegistry from several threads: types added (a plugin loaded, a
// Python block registered) while other threads look types up, as a
// sweep's workers do. Built by the tsan preset too.
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "roterr/framework/block_registry.h"
#include "roterr/framework/primitives/gain.h"

namespace roterr {
namespace {

void AddGain(BlockRegistry& r, const std::string& name) {
  r.Add<GainParams>(name, "a gain", [](const GainParams& p) {
    return std::make_unique<Gain>(1, p);
  });
}

TEST(BlockRegistryThreadsTest, TypesAddedWhileOthersLookThemUp) {
  BlockRegistry r;
  AddGain(r, "first");
  const BlockType* first = r.Find("first");
  std::atomic<bool> stop{false};
  std::atomic<int> lookups{0};
  std::thread reader([&] {
    while (!stop.load()) {
      // The first type stays where it was, and every listed type is whole.
      if (r.Find("first") != first) ADD_FAILURE() << "the first type moved";
      const int n = r.size();
      for (int i = 0; i < n; ++i)
        if (r.at(i).name.empty()) ADD_FAILURE() << "type " << i << " has no name";
      if (static_cast<int>(r.type_names().size()) < n) ADD_FAILURE() << "names lost";
      lookups.fetch_add(1);
    }
  });
  for (int i = 0; i < 300; ++i) AddGain(r, "t" + std::to_string(i));
  while (lookups.load() < 10) std::this_thread::yield();
  stop = true;
  reader.join();
  EXPECT_EQ(r.size(), 301);
  EXPECT_EQ(r.Find("first"), first);
  ASSERT_NE(r.Find("t299"), nullptr);
  EXPECT_EQ(r.Find("t299")->MakeDefault()->type_name(), "Gain");
}

}  // namespace
}  // namespace roterr
