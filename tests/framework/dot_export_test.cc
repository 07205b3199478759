#include "roterr/framework/dot_export.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/integrator.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

TEST(DotExportTest, NestedDiagramsBecomeClusters) {
  DiagramBuilder inner_b;
  auto* k = inner_b.AddSystem("k", std::make_unique<Gain>(1, -2.0));
  inner_b.ExportInput(k->u(), "in");
  inner_b.ExportOutput(k->y(), "out");
  DiagramBuilder b;
  b.AddSystem("inner", inner_b.Build("inner"));
  auto* x = b.AddSystem("x", std::make_unique<Integrator>(1));
  b.Connect("x.y", "inner.in");
  b.Connect("inner.out", "x.u");
  auto d = b.Build("outer");
  const std::string dot = ToDot(*d);
  EXPECT_THAT(dot, HasSubstr("digraph roterr {"));
  EXPECT_THAT(dot, HasSubstr("subgraph \"cluster_inner\" {"));
  EXPECT_THAT(dot, HasSubstr("label=\"inner\""));
  EXPECT_THAT(dot, HasSubstr("k\\n(Gain)"));
  EXPECT_THAT(dot, HasSubstr("x\\n(Integrator)"));
  // Edges go leaf port to leaf port, through the nested diagram's exports.
  (void)x;
  (void)k;
  const std::string x_id = "\"x\"";
  const std::string k_id = "\"inner/k\"";
  EXPECT_THAT(dot, HasSubstr(x_id + ":o0 -> " + k_id + ":i0;"));
  EXPECT_THAT(dot, HasSubstr(k_id + ":o0 -> " + x_id + ":i0;"));
  // The same diagram always gives the same text.
  EXPECT_EQ(dot, ToDot(*d));
}

// Node ids are the blocks' paths, quoted: names that differ only in
// characters other than letters and digits stay apart.
TEST(DotExportTest, DifferentBlocksGetDifferentIds) {
  DiagramBuilder b;
  b.AddSystem("a-b", std::make_unique<Gain>(1, 1.0));
  b.AddSystem("a_b", std::make_unique<Gain>(1, 1.0));
  b.Connect("a-b.y", "a_b.u");
  b.ExportInput(b.GetSystem("a-b").GetInputPort("u"), "u");
  auto d = b.Build();
  const std::string dot = ToDot(*d);
  EXPECT_THAT(dot, HasSubstr("  \"a-b\" [shape=record"));
  EXPECT_THAT(dot, HasSubstr("  \"a_b\" [shape=record"));
  EXPECT_THAT(dot, HasSubstr("\"a-b\":o0 -> \"a_b\":i0;"));
}

}  // namespace
}  // namespace roterr
