// input.csg parsing: every node kind read into the tree, every problem collected with its JSON
// Pointer (typos with a suggestion, bad numbers, wrong types, unknown keys, size limits), and a
// parsed tree evaluated (so the parser's output is what the evaluator expects).
#include "config/csg_parse.h"

#include "pipeline/csg.h"

#include <gtest/gtest.h>

#include <string>

namespace meshprep::config {
namespace {

using nlohmann::json;

struct Parsed {
  CsgTree tree;
  Diagnostics diag;
};

Parsed parse(const std::string& text) {
  Parsed p;
  p.tree = parse_csg(json::parse(text), "/input/csg", p.diag);
  return p;
}

bool has(const Diagnostics& d, const std::string& pointer, const std::string& fragment) {
  for (const auto& i : d.items())
    if (i.pointer == pointer && i.message.find(fragment) != std::string::npos) return true;
  return false;
}

TEST(CsgParse, AllKindsRoundTrip) {
  const Parsed p = parse(R"({"difference": [
      {"union": [
        {"box": {"min": [0, 0, 0], "max": [4, 3, 2]}},
        {"sphere": {"center": [2, 1.5, 2], "radius": 0.5}},
        {"capsule": {"a": [0, 0, 0], "b": [1, 0, 0], "radius": 0.25}},
        {"torus": {"center": [2, 1.5, 0], "major_radius": 1, "minor_radius": 0.2}},
        {"intersection": [{"sphere": {"center": [0, 0, 0], "radius": 1}}, {"box": {"min": [-1, -1, 0], "max": [1, 1, 1]}}]}
      ]},
      {"cylinder": {"a": [2, 1.5, -1], "b": [2, 1.5, 3], "radius": 0.4}},
      {"transform": {"translate": [1, 0, 0], "rotate_deg": [0, 0, 45], "scale": 2,
                     "child": {"mesh": {"path": "part.stl"}}}},
      {"transform": {"scale": [1, 2, 3], "child": {"sphere": {"center": [9, 9, 9], "radius": 0.1}}}},
      {"milling": {"tool": {"type": "ball", "radius": 0.3, "length": 4},
                   "path": [[0.5, 0.5, 1.8], [3.5, 0.5, 1.8], [3.5, 2.5, 1.6]]}}
    ]})");
  ASSERT_TRUE(p.diag.ok()) << p.diag.summary();
  const auto& diff = std::get<csg::Difference>(p.tree.root.v);
  ASSERT_EQ(diff.children.size(), 5u);
  const auto& un = std::get<csg::Union>(diff.children[0].v);
  ASSERT_EQ(un.children.size(), 5u);
  EXPECT_EQ(std::get<csg::Box>(un.children[0].v).max, Vec3(4, 3, 2));
  EXPECT_EQ(std::get<csg::Sphere>(un.children[1].v).radius, 0.5);
  EXPECT_EQ(std::get<csg::Torus>(un.children[3].v).axis, Vec3(0, 0, 1));  // the default axis
  const auto& tr = std::get<csg::Transform>(diff.children[2].v);
  EXPECT_EQ(tr.scale, Vec3(2, 2, 2));
  EXPECT_EQ(tr.rotate_deg, Vec3(0, 0, 45));
  EXPECT_EQ(std::get<csg::MeshSolid>(tr.child[0].v).path, "part.stl");
  EXPECT_EQ(std::get<csg::Transform>(diff.children[3].v).scale, Vec3(1, 2, 3));
  const auto& mill = std::get<csg::Milling>(diff.children[4].v);
  EXPECT_EQ(mill.tool.type, csg::MillingTool::Type::Ball);
  EXPECT_EQ(mill.path.size(), 3u);
  EXPECT_EQ(mill.path[2], Vec3(3.5, 2.5, 1.6));
  std::size_t nodes = 0;
  csg::for_each_node(p.tree.root, [&](const csg::Node&) { ++nodes; });
  EXPECT_EQ(nodes, 15u);
}

TEST(CsgParse, ParsedTreeEvaluates) {
  const Parsed p = parse(R"({"difference": [{"box": {"min": [0, 0, 0], "max": [2, 2, 2]}},
                                            {"sphere": {"center": [2, 2, 2], "radius": 1}}]})");
  ASSERT_TRUE(p.diag.ok()) << p.diag.summary();
  EXPECT_TRUE(csg_contains(p.tree, Vec3(0.5, 0.5, 0.5)));
  EXPECT_FALSE(csg_contains(p.tree, Vec3(1.9, 1.9, 1.9)));
  const auto [lo, hi] = csg_bounds(p.tree);
  EXPECT_EQ(lo, Vec3(0, 0, 0));
  EXPECT_EQ(hi, Vec3(2, 2, 2));
}

TEST(CsgParse, UnknownKindWithSuggestionAtItsPointer) {
  const Parsed p = parse(R"({"union": [{"box": {"min": [0,0,0], "max": [1,1,1]}}, {"sphre": {"radius": 1}}]})");
  ASSERT_EQ(p.diag.items().size(), 1u) << p.diag.summary();
  EXPECT_EQ(p.diag.items()[0].pointer, "/input/csg/union/1/sphre");
  EXPECT_NE(p.diag.items()[0].message.find("unknown value 'sphre' (did you mean 'sphere'?)"), std::string::npos)
      << p.diag.items()[0].message;
}

TEST(CsgParse, EveryProblemCollected) {
  const Parsed p = parse(R"({"union": [
      {"sphere": {"center": [0, 0], "radius": -1}},
      {"box": {"min": [0, 0, 0], "max": [1, -1, 1]}},
      {"cylinder": {"a": [0, 0, 0], "b": [0, 0, 1], "radius": 0, "colour": "red"}},
      {"milling": {"tool": {"type": "bal", "radius": 1, "length": 5}, "path": [[0, 0, 0]]}},
      {"torus": {"center": [0, 0, 0], "axis": [0, 0, 0], "major_radius": 1, "minor_radius": 2}},
      {"transform": {"scale": [1, 0, 1], "rotate_deg": "x", "child": {"box": {"min": [0,0,0], "max": [1,1,1]}}}},
      {"capsule": {"a": [0, "1", 0], "b": [0, 0, 1], "radius": 1}},
      {"box": {"min": [0, 0, 0], "max": [1, 1, 1]}, "sphere": {"radius": 1}},
      [1, 2],
      {"union": []},
      {"mesh": {"path": 3}},
      {"milling": {"tool": {"type": "ball", "radius": 1, "length": 1.5}, "path": [[0,0,0], [1,0,0]]}}
    ]})");
  const Diagnostics& d = p.diag;
  const std::string u = "/input/csg/union/";
  EXPECT_TRUE(has(d, u + "0/sphere/center", "array of 3 numbers")) << d.summary();
  EXPECT_TRUE(has(d, u + "0/sphere/radius", "must be > 0")) << d.summary();
  EXPECT_TRUE(has(d, u + "1/box/max", "min must be below max")) << d.summary();
  EXPECT_TRUE(has(d, u + "2/cylinder/radius", "must be > 0")) << d.summary();
  EXPECT_TRUE(has(d, u + "2/cylinder/colour", "unknown key 'colour'")) << d.summary();
  EXPECT_TRUE(has(d, u + "3/milling/tool/type", "did you mean 'ball'?")) << d.summary();
  EXPECT_TRUE(has(d, u + "3/milling/path", "at least 2 points")) << d.summary();
  EXPECT_TRUE(has(d, u + "4/torus/axis", "nonzero")) << d.summary();
  EXPECT_TRUE(has(d, u + "4/torus/minor_radius", "below major_radius")) << d.summary();
  EXPECT_TRUE(has(d, u + "5/transform/scale/1", "> 0")) << d.summary();
  EXPECT_TRUE(has(d, u + "5/transform/rotate_deg", "array of 3 numbers")) << d.summary();
  EXPECT_TRUE(has(d, u + "6/capsule/a/1", "must be a number")) << d.summary();
  EXPECT_TRUE(has(d, u + "7", "exactly one key")) << d.summary();
  EXPECT_TRUE(has(d, u + "8", "must be an object")) << d.summary();
  EXPECT_TRUE(has(d, u + "9/union", "non-empty array")) << d.summary();
  EXPECT_TRUE(has(d, u + "10/mesh/path", "non-empty string")) << d.summary();
  EXPECT_TRUE(has(d, u + "11/milling/tool/length", "diameter")) << d.summary();
  EXPECT_EQ(d.items().size(), 17u) << d.summary();
}

TEST(CsgParse, NonFiniteNumbers) {
  // JSON has no literal for infinity; a value from code (or an overflowing literal read as a
  // double by another path) must still be refused with its pointer.
  json j = {{"sphere", {{"center", {0.0, std::numeric_limits<double>::infinity(), 0.0}}, {"radius", std::nan("")}}}};
  Diagnostics d;
  parse_csg(j, "/input/csg", d);
  EXPECT_TRUE(has(d, "/input/csg/sphere/center/1", "finite")) << d.summary();
  EXPECT_TRUE(has(d, "/input/csg/sphere/radius", "finite")) << d.summary();
}

TEST(CsgParse, DepthLimit) {
  json j = {{"sphere", {{"center", {0, 0, 0}}, {"radius", 1}}}};
  for (int i = 0; i < kMaxCsgDepth + 5; ++i) j = json{{"union", json::array({j})}};
  Diagnostics d;
  parse_csg(j, "/input/csg", d);
  ASSERT_EQ(d.items().size(), 1u) << d.summary();
  EXPECT_NE(d.items()[0].message.find("deeper than 64"), std::string::npos);
  // The pointer names the node at depth 65: 64 "/union/0" steps below the root.
  std::string expect = "/input/csg";
  for (int i = 0; i < kMaxCsgDepth; ++i) expect += "/union/0";
  EXPECT_EQ(d.items()[0].pointer, expect);

  json ok = {{"sphere", {{"center", {0, 0, 0}}, {"radius", 1}}}};
  for (int i = 0; i < kMaxCsgDepth - 1; ++i) ok = json{{"union", json::array({ok})}};
  Diagnostics d2;
  parse_csg(ok, "/input/csg", d2);
  EXPECT_TRUE(d2.ok()) << d2.summary();
}

TEST(CsgParse, NodeCountLimit) {
  json kids = json::array();
  const json s = {{"sphere", {{"center", {0, 0, 0}}, {"radius", 1}}}};
  for (std::size_t i = 0; i < kMaxCsgNodes + 10; ++i) kids.push_back(s);
  Diagnostics d;
  parse_csg(json{{"union", kids}}, "/input/csg", d);
  ASSERT_EQ(d.items().size(), 1u) << d.items().size();
  EXPECT_NE(d.items()[0].message.find("more than 100000 nodes"), std::string::npos);
  EXPECT_EQ(d.items()[0].pointer, "/input/csg/union/99999");
}

}  // namespace
}  // namespace meshprep::config
