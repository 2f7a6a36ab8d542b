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

// A chain of two nodes, written once, used as one node.
const char* kChain = R"(graph: chain
inputs:
  frame: { doc: the picture }
  state: { optional: true }
outputs:
  sum: add.sum
  raw: scale.out
nodes:
  scale: { type: test.gain, inputs: { in: in.frame, aux: in.state } }
  add:   { type: test.add, inputs: { a: scale.out, b: add.sum@-1 }, params: { bias: 1 } }
)";

TEST(Subgraph, ItsNodesJoinTheGraphUnderTheirNamesWithItsInputsConnected) {
  auto d = temp_dir("subgraph");
  write(d / "chains", "two.yaml", kChain);
  write(d, "g.yaml", R"(graph: g
executor: realtime
threads: { image: {}, io: {} }
nodes:
  src:   { type: test.counter, thread: io }
  add:   { params: { bias: 3 } }           # an override above the use that brings the node
  chain: { type: chains/two.yaml, inputs: { frame: { from: src.out, policy: latest } }, thread: image }
  sink:  { type: test.collect, inputs: { in: chain.sum, last: chain.raw@-1 }, thread: io }
)");
  auto doc = load_graph_file(d / "g.yaml", {"scale.gain=2"});
  ASSERT_EQ(doc.nodes.size(), 4u);
  EXPECT_EQ(doc.node("chain"), nullptr);
  const auto* scale = doc.node("scale");
  ASSERT_NE(scale, nullptr);
  ASSERT_EQ(scale->inputs.size(), 1u);  // the optional state, unconnected, is dropped
  EXPECT_EQ(scale->inputs[0].src_node, "src");
  EXPECT_EQ(scale->inputs[0].policy, "latest");
  EXPECT_EQ(scale->inputs[0].src_loc.file, (d / "g.yaml").string());  // a bad source is shown where it was written
  EXPECT_EQ(scale->loc.str(), (d / "chains" / "two.yaml").string() + ":9:3");
  EXPECT_EQ(scale->thread, "image");
  EXPECT_EQ(scale->group, "chain");
  EXPECT_EQ(scale->params[0].value.as<double>(), 2);  // --set reaches inside by the node's own name
  const auto* add = doc.node("add");
  EXPECT_EQ(add->params[0].value.as<int>(), 3);
  EXPECT_EQ(add->inputs[1].delay, 1);
  const auto* sink = doc.node("sink");
  EXPECT_EQ(sink->inputs[0].src_node, "add");
  EXPECT_EQ(sink->inputs[0].src_port, "sum");
  EXPECT_EQ(sink->inputs[1].src_node, "scale");
  EXPECT_EQ(sink->inputs[1].delay, 1);
  EXPECT_EQ(sink->thread, "io");

  // The resolved graph is the expanded one, says where the nodes came from, and loads again as is.
  const std::string yaml = to_yaml(doc);
  EXPECT_NE(yaml.find("# from subgraph chain"), std::string::npos);
  auto again = load_graph_text(yaml, "again.yaml");
  EXPECT_EQ(to_yaml(again).find("subgraph"), std::string::npos);
  ASSERT_EQ(again.nodes.size(), 4u);
  EXPECT_EQ(again.node("sink")->inputs[0].src_node, "add");

  // A variant of the graph swaps an inner node by its name, as it would a node written out.
  write(d, "variant.yaml", "extends: g.yaml\nnodes:\n  add: { type: test.faulty }\n");
  EXPECT_EQ(load_graph_file(d / "variant.yaml").node("add")->type, "test.faulty");
}

TEST(Subgraph, MistakesAreNamedWhereTheyWereWritten) {
  auto d = temp_dir("subgraph_bad");
  write(d, "two.yaml", kChain);
  auto first = [&](const std::string& text) {
    write(d, "g.yaml", text);
    return error_of([&] { load_graph_file(d / "g.yaml"); }).diagnostics.at(0);
  };
  auto e = first("nodes:\n  src: { type: test.counter }\n  c: { type: two.yaml, inputs: { fram: src.out } }\n");
  EXPECT_NE(e.message.find("no input 'fram' on subgraph 'c' (two.yaml); did you mean 'frame'?"), std::string::npos) << e.str();
  EXPECT_EQ(e.loc.line, 3);
  e = first("nodes:\n  c: { type: two.yaml }\n");
  EXPECT_NE(e.message.find("required input 'frame' of subgraph 'c'"), std::string::npos) << e.str();
  e = first("nodes:\n  src: { type: test.counter }\n  c: { type: two.yaml, inputs: { frame: src.out } }\n"
            "  k: { type: test.collect, inputs: { in: c.summ } }\n");
  EXPECT_NE(e.message.find("no output 'summ' on subgraph 'c'"), std::string::npos) << e.str();
  EXPECT_NE(e.message.find("did you mean 'sum'?"), std::string::npos);
  EXPECT_EQ(e.loc.str(), (d / "g.yaml").string() + ":4:42");
  e = first("nodes:\n  add: { type: test.counter }\n  c: { type: two.yaml, inputs: { frame: add.out } }\n");
  EXPECT_NE(e.message.find("brings node 'add'"), std::string::npos) << e.str();
  e = first("nodes:\n  src: { type: test.counter }\n  c: { type: two.yaml, inputs: { frame: src.out } }\n"
            "  add: { type: test.collect }\n");
  EXPECT_NE(e.message.find("node 'add' is already brought by subgraph 'c'"), std::string::npos) << e.str();
  e = first("nodes:\n  src: { type: test.counter }\n  c: { type: two.yaml, inputs: { frame: src.out }, params: { bias: 2 } }\n");
  EXPECT_NE(e.message.find("takes no params"), std::string::npos) << e.str();
  e = first("nodes:\n  c: { type: g.yaml }\n");
  EXPECT_NE(e.message.find("subgraph loop"), std::string::npos) << e.str();

  // Inside the subgraph file: an undeclared in.X and an output naming no node, at their lines there.
  write(d, "broken.yaml", "inputs: { frame: {} }\noutputs: { out: nobody.out }\nnodes:\n  a: { type: test.gain, inputs: { in: in.frme } }\n");
  auto all = error_of([&] { load_graph_text("nodes:\n  b: { type: broken.yaml }\n", "h.yaml", d); }).diagnostics;
  ASSERT_GE(all.size(), 2u);
  EXPECT_EQ(all[0].loc.str(), (d / "broken.yaml").string() + ":4:39");
  EXPECT_NE(all[0].message.find("reads in.frme, which inputs: does not declare; did you mean 'frame'?"), std::string::npos);
  EXPECT_NE(all[1].message.find("output 'out' names node 'nobody'"), std::string::npos) << all[1].str();

  // A subgraph is not a graph to run, and a graph is not a subgraph to use.
  e = error_of([&] { load_graph_file(d / "two.yaml"); }).diagnostics.at(0);
  EXPECT_NE(e.message.find("is a subgraph"), std::string::npos);
  write(d, "plain.yaml", "nodes:\n  x: { type: test.counter }\n");
  e = first("nodes:\n  c: { type: plain.yaml }\n");
  EXPECT_NE(e.message.find("is a graph, not a subgraph"), std::string::npos) << e.str();

  // --set with the use's name in front says the rule instead of "no node".
  write(d, "g.yaml", "nodes:\n  src: { type: test.counter }\n  c: { type: two.yaml, inputs: { frame: src.out } }\n");
  auto doc = load_graph_file(d / "g.yaml");
  e = error_of([&] { apply_set(doc, "c.add.bias=2"); }).diagnostics.at(0);
  EXPECT_NE(e.message.find("its nodes keep their own names, so --set add.bias=2 reaches inside"), std::string::npos) << e.str();
  apply_set(doc, "add.inputs.b=c.raw@-1");
  EXPECT_EQ(doc.node("add")->inputs[1].src_node, "scale");
}

}  // namespace
}  // namespace skygraph::engine
