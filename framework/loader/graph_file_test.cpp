#include "loader/graph_file.hpp"

#include <gtest/gtest.h>
#include <skygraph/harness.hpp>

#include <fstream>

namespace skygraph::engine {
namespace {

fs::path write(const fs::path& dir, const std::string& name, const std::string& text) {
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

fs::path temp_dir(const std::string& name) { return scratch_dir("gf_" + name); }

GraphError error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const GraphError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a GraphError";
  return GraphError(Loc{}, "");
}

TEST(GraphFile, ParsesNodesInputsParamsAndBackEdges) {
  auto doc = load_graph_text(R"(graph: g
executor: realtime
threads: { image: {}, control: { rate_hz: 30 } }
nodes:
  a: { type: test.counter, params: { count: 5 }, thread: image }
  b:
    type: test.add
    thread: control
    inputs:
      a: a.out
      b: { from: b.sum@-1, policy: latest, capacity: 2 }
)", "g.yaml");
  EXPECT_EQ(doc.name, "g");
  EXPECT_EQ(doc.executor, "realtime");
  ASSERT_EQ(doc.threads.size(), 2u);
  EXPECT_EQ(doc.threads[1].rate_hz, 30);
  ASSERT_EQ(doc.nodes.size(), 2u);
  const auto& b = doc.nodes[1];
  EXPECT_EQ(b.thread, "control");
  ASSERT_EQ(b.inputs.size(), 2u);
  EXPECT_EQ(b.inputs[0].src_node, "a");
  EXPECT_EQ(b.inputs[0].src_port, "out");
  EXPECT_EQ(b.inputs[0].delay, 0);
  EXPECT_EQ(b.inputs[1].delay, 1);
  EXPECT_EQ(b.inputs[1].policy, "latest");
  EXPECT_EQ(b.inputs[1].capacity, 2);
  EXPECT_EQ(b.inputs[1].loc.line, 11);
  EXPECT_EQ(doc.nodes[0].params[0].name, "count");
  EXPECT_EQ(doc.nodes[0].params[0].loc.line, 5);
}

TEST(GraphFile, MalformedYamlNamesLineAndColumn) {
  auto e = error_of([] { load_graph_text("nodes:\n  a: { type: x\n  b: [\n", "bad.yaml"); });
  ASSERT_EQ(e.diagnostics.size(), 1u);
  EXPECT_EQ(e.diagnostics[0].loc.file, "bad.yaml");
  EXPECT_GT(e.diagnostics[0].loc.line, 1);
  EXPECT_NE(e.diagnostics[0].message.find("malformed YAML"), std::string::npos);
}

TEST(GraphFile, UnknownKeysAreErrorsWithSuggestions) {
  auto e = error_of([] { load_graph_text("graph: g\nnodse: {}\n", "k.yaml"); });
  ASSERT_GE(e.diagnostics.size(), 1u);
  EXPECT_EQ(e.diagnostics[0].loc.str(), "k.yaml:2:1");
  EXPECT_NE(e.diagnostics[0].message.find("unknown key 'nodse'"), std::string::npos);
  EXPECT_NE(e.diagnostics[0].message.find("did you mean 'nodes'?"), std::string::npos);

  auto e2 = error_of([] { load_graph_text("nodes:\n  a: { type: t, parms: {} }\n", "k.yaml"); });
  EXPECT_EQ(e2.diagnostics[0].loc.str(), "k.yaml:2:17");
  EXPECT_NE(e2.diagnostics[0].message.find("did you mean 'params'?"), std::string::npos);
}

TEST(GraphFile, DuplicateNodeName) {
  auto e = error_of([] { load_graph_text("nodes:\n  a: { type: t }\n  a: { type: u }\n", "d.yaml"); });
  EXPECT_EQ(e.diagnostics[0].loc.str(), "d.yaml:3:3");
  EXPECT_NE(e.diagnostics[0].message.find("duplicate node name 'a' (first at line 2)"), std::string::npos);
}

TEST(GraphFile, BadInputReference) {
  auto e = error_of([] { load_graph_text("nodes:\n  a: { type: t, inputs: { x: nodot } }\n", "i.yaml"); });
  EXPECT_EQ(e.diagnostics[0].loc.line, 2);
  EXPECT_NE(e.diagnostics[0].message.find("expected node.port"), std::string::npos);
}

TEST(GraphFile, ExtendsMergesParamsInputsAndReplacesNodes) {
  auto d = temp_dir("extends");
  write(d, "base.yaml", R"(graph: base
nodes:
  src: { type: test.counter, params: { count: 5, gap: 2 } }
  add: { type: test.add, inputs: { a: src.out }, params: { bias: 1 } }
  sink: { type: test.collect, inputs: { in: add.sum } }
  extra: { type: test.collect }
)");
  write(d, "variant.yaml", R"(extends: base.yaml
graph: variant
nodes:
  src: { params: { count: 7 } }
  add: { type: test.faulty }
  sink: { type: test.collect, replace: true }
  extra: ~
)");
  auto doc = load_graph_file(d / "variant.yaml");
  EXPECT_EQ(doc.name, "variant");
  ASSERT_EQ(doc.nodes.size(), 3u);
  const auto* src = doc.node("src");
  ASSERT_EQ(src->params.size(), 2u);
  EXPECT_EQ(src->params[0].value.as<int>(), 7);  // overridden
  EXPECT_EQ(src->params[1].value.as<int>(), 2);  // inherited
  EXPECT_EQ(src->params[0].loc.file, (d / "variant.yaml").string());
  const auto* add = doc.node("add");
  EXPECT_EQ(add->type, "test.faulty");
  ASSERT_EQ(add->inputs.size(), 1u);  // wiring kept across the type change
  EXPECT_TRUE(add->params[0].carried_over);
  EXPECT_TRUE(doc.node("sink")->inputs.empty());  // replaced wholesale
  EXPECT_EQ(doc.node("extra"), nullptr);
  ASSERT_EQ(doc.files.size(), 2u);  // relative inputs resolve against both files' folders
  EXPECT_EQ(doc.files[1], d / "base.yaml");
}

TEST(GraphFile, ExtendsLoopAndMissingFile) {
  auto d = temp_dir("loop");
  write(d, "a.yaml", "extends: b.yaml\nnodes: {}\n");
  write(d, "b.yaml", "extends: a.yaml\nnodes: {}\n");
  auto e = error_of([&] { load_graph_file(d / "a.yaml"); });
  EXPECT_NE(e.diagnostics[0].message.find("extends loop: a.yaml -> b.yaml -> a.yaml"), std::string::npos);
  EXPECT_EQ(e.diagnostics[0].loc.line, 1);
  EXPECT_EQ(e.diagnostics[0].loc.col, 10);

  write(d, "c.yaml", "graph: c\nextends: nope.yaml\n");
  auto e2 = error_of([&] { load_graph_file(d / "c.yaml"); });
  EXPECT_EQ(e2.diagnostics[0].loc.str(), (d / "c.yaml").string() + ":2:10");
  EXPECT_NE(e2.diagnostics[0].message.find("cannot open graph file"), std::string::npos);
}

TEST(GraphFile, SetOverridesParamsTypesAndInputs) {
  auto doc = load_graph_text(R"(nodes:
  src: { type: test.counter, params: { count: 5 } }
  add: { type: test.add, inputs: { a: src.out }, params: { bias: 1 } }
)", "s.yaml");
  apply_set(doc, "src.count=9");
  apply_set(doc, "add.type=test.faulty");
  apply_set(doc, "add.inputs.b=add.out@-1");
  apply_set(doc, "executor=realtime");
  EXPECT_EQ(doc.node("src")->params[0].value.as<int>(), 9);
  EXPECT_EQ(doc.node("add")->type, "test.faulty");
  EXPECT_EQ(doc.node("add")->inputs[1].delay, 1);
  EXPECT_EQ(doc.executor, "realtime");

  auto e = error_of([&] { apply_set(doc, "scr.count=1"); });
  EXPECT_NE(e.diagnostics[0].message.find("no node 'scr' in graph; did you mean 'src'?"), std::string::npos);
  EXPECT_EQ(e.diagnostics[0].loc.str(), "--set scr.count=1");
  EXPECT_THROW(apply_set(doc, "nonsense"), GraphError);
}

TEST(GraphFile, ResolvedYamlRoundTrips) {
  auto doc = load_graph_text(R"(graph: r
nodes:
  src: { type: test.counter, params: { count: 5 } }
  add: { type: test.add, inputs: { a: src.out, b: { from: add.sum@-1, policy: latest } } }
)", "r.yaml");
  auto again = load_graph_text(to_yaml(doc), "again.yaml");
  EXPECT_EQ(to_yaml(again), to_yaml(doc));
  EXPECT_EQ(again.node("add")->inputs[1].policy, "latest");
}

}  // namespace
}  // namespace skygraph::engine
