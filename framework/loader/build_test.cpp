#include "loader/build.hpp"

#include <gtest/gtest.h>

#include "engine/test_nodes.hpp"

namespace skygraph::engine {
namespace {

class util_frame_sink_for_test : public Node {
 public:
  static constexpr Input<Frame> kFrame{"frame"};
  static NodeSpec spec() { return skygraph::spec("test.frame_sink", Kind::sink, "takes frames", kFrame); }
  void process(Context&) override {}
};

class Build : public ::testing::Test {
 protected:
  void SetUp() override { testing::register_test_nodes(reg); }
  Graph build(const std::string& yaml, BuildOptions opt = {}) {
    return build_graph(load_graph_text(yaml, "v.yaml"), reg, opt);
  }
  Diagnostic first_error(const std::string& yaml) {
    try {
      build(yaml);
    } catch (const GraphError& e) {
      return e.diagnostics.at(0);
    }
    ADD_FAILURE() << "graph was accepted";
    return {};
  }
  Registry reg;
};

TEST_F(Build, ValidGraphIsOrderedSourcesFirst) {
  auto g = build(R"(nodes:
  sink: { type: test.collect, inputs: { in: add.sum } }
  add:  { type: test.add, inputs: { a: src.out, b: add.sum@-1 } }
  src:  { type: test.counter }
)");
  ASSERT_EQ(g.order.size(), 3u);
  EXPECT_EQ(g.nodes[g.order[0]].name, "src");
  EXPECT_EQ(g.nodes[g.order[1]].name, "add");
  EXPECT_EQ(g.nodes[g.order[2]].name, "sink");
  EXPECT_EQ(g.nodes[1].inputs[1].delay, 1);
  EXPECT_NE(g.nodes[0].node.get(), nullptr);
}

TEST_F(Build, UnknownNodeTypeSuggests) {
  auto d = first_error("nodes:\n  a: { type: test.countr }\n");
  EXPECT_EQ(d.loc.str(), "v.yaml:2:14");
  EXPECT_NE(d.message.find("unknown node type 'test.countr'"), std::string::npos);
  EXPECT_NE(d.message.find("did you mean 'test.counter'?"), std::string::npos);
}

TEST_F(Build, UnknownInputPortSuggests) {
  auto d = first_error("nodes:\n  s: { type: test.counter }\n  c: { type: test.collect, inputs: { inn: s.out } }\n");
  EXPECT_EQ(d.loc.str(), "v.yaml:3:38");
  EXPECT_NE(d.message.find("no input port 'inn' on c (test.collect); did you mean 'in'?"), std::string::npos);
}

TEST_F(Build, UnknownOutputPortAndNode) {
  auto d = first_error("nodes:\n  s: { type: test.counter }\n  c: { type: test.collect, inputs: { in: s.outt } }\n");
  EXPECT_EQ(d.loc.line, 3);
  EXPECT_NE(d.message.find("no output port 'outt' on s (test.counter); did you mean 'out'?"), std::string::npos);
  auto d2 = first_error("nodes:\n  src: { type: test.counter }\n  c: { type: test.collect, inputs: { in: scr.out } }\n");
  EXPECT_NE(d2.message.find("names node 'scr', which is not in the graph; did you mean 'src'?"), std::string::npos);
}

TEST_F(Build, PortTypeMismatchNamesBothTypes) {
  reg.add<util_frame_sink_for_test>();
  auto d = first_error("nodes:\n  s: { type: test.counter }\n  f: { type: test.frame_sink, inputs: { frame: s.out } }\n");
  EXPECT_EQ(d.loc.str(), "v.yaml:3:48");
  EXPECT_NE(d.message.find("type mismatch: s.out is Scalar but input 'frame' of f (test.frame_sink) takes Frame"),
            std::string::npos);
}

TEST_F(Build, RequiredInputUnconnected) {
  auto d = first_error("nodes:\n  a: { type: test.add }\n");
  EXPECT_EQ(d.loc.str(), "v.yaml:2:3");
  EXPECT_NE(d.message.find("required input 'a' (Scalar) of a (test.add) is not connected"), std::string::npos);
}

TEST_F(Build, CycleWithoutBackEdge) {
  auto d = first_error(R"(nodes:
  s: { type: test.counter }
  x: { type: test.add, inputs: { a: s.out, b: y.sum } }
  y: { type: test.add, inputs: { a: x.sum } }
)");
  EXPECT_NE(d.message.find("cycle without a back edge: "), std::string::npos);
  EXPECT_TRUE(d.message.find("x -> y -> x") != std::string::npos || d.message.find("y -> x -> y") != std::string::npos)
      << d.message;
  EXPECT_NE(d.message.find("@-1"), std::string::npos);
  // The same loop with @-1 is fine.
  EXPECT_NO_THROW(build(R"(nodes:
  s: { type: test.counter }
  x: { type: test.add, inputs: { a: s.out, b: y.sum@-1 } }
  y: { type: test.add, inputs: { a: x.sum } }
)"));
}

TEST_F(Build, ParameterWrongTypeAndOutOfRange) {
  auto d = first_error("nodes:\n  s: { type: test.counter, params: { count: many } }\n");
  EXPECT_EQ(d.loc.str(), "v.yaml:2:38");
  EXPECT_NE(d.message.find("parameter 'count' of s (test.counter) expects an integer, got 'many'"), std::string::npos);
  auto d2 = first_error("nodes:\n  s: { type: test.counter, params: { count: -3 } }\n");
  EXPECT_NE(d2.message.find("must be >= 0, got -3"), std::string::npos);
  auto d3 = first_error("nodes:\n  s: { type: test.counter, params: { count: 2.5 } }\n");
  EXPECT_NE(d3.message.find("expects an integer, got '2.5'"), std::string::npos);
  auto d4 = first_error("nodes:\n  f: { type: test.faulty, params: { throw_in: opne } }\n");
  EXPECT_NE(d4.message.find("must be one of none|open|process|close|wrong_type, got 'opne'"), std::string::npos);
  auto d5 = first_error("nodes:\n  s: { type: test.counter, params: { cuont: 3 } }\n");
  EXPECT_NE(d5.message.find("unknown parameter 'cuont' of s (test.counter); did you mean 'count'?"), std::string::npos);
}

// A file parameter whose value the filesystem cannot even look up (a name past NAME_MAX) is a
// "does not exist" diagnostic at its key, not an exception out of the loader (found by fuzz.graph).
class util_file_reader_for_test : public Node {
 public:
  static constexpr Param<std::string> kPath{"path", "", "a file", existing_path()};
  static NodeSpec spec() { return skygraph::spec("test.file_reader", Kind::source, "reads a file", kPath); }
  void process(Context&) override {}
};

TEST_F(Build, UnreadableFileNameIsAMissingFile) {
  reg.add<util_file_reader_for_test>("<test>");
  const std::string name = "/nonexistent/" + std::string(5000, 'a') + ".avi";
  auto d = first_error("nodes:\n  f: { type: test.file_reader, params: { path: " + name + " } }\n");
  EXPECT_EQ(d.loc.str(), "v.yaml:2:42");  // at the key
  EXPECT_NE(d.message.find("parameter 'path' of f (test.file_reader): '" + name + "' does not exist"), std::string::npos)
      << d.message;
  auto relative = first_error("nodes:\n  f: { type: test.file_reader, params: { path: " + std::string(5000, 'b') + " } }\n");
  EXPECT_NE(relative.message.find("does not exist"), std::string::npos) << relative.message;
}

TEST_F(Build, SetErrorsPointAtTheArgument) {
  auto doc = load_graph_text("nodes:\n  s: { type: test.counter }\n", "v.yaml");
  apply_set(doc, "s.count=abc");
  try {
    build_graph(doc, reg);
    FAIL();
  } catch (const GraphError& e) {
    EXPECT_EQ(e.diagnostics[0].loc.str(), "--set s.count=abc");
    EXPECT_NE(e.diagnostics[0].message.find("expects an integer"), std::string::npos);
  }
}

TEST_F(Build, TypeChangeDropsParamsTheNewTypeLacks) {
  auto doc = load_graph_text("nodes:\n  s: { type: test.counter }\n  c: { type: test.collect, inputs: { in: s.out }, params: { sleep_us: 2 } }\n", "v.yaml");
  apply_set(doc, "c.type=test.faulty");
  Graph g = build_graph(doc, reg);  // bias belongs to test.add only: dropped, not an error
  EXPECT_EQ(g.nodes[1].spec.type, "test.faulty");
}

TEST_F(Build, UndeclaredThread) {
  auto d = first_error("executor: realtime\nthreads: { image: {} }\nnodes:\n  s: { type: test.counter, thread: imgae }\n");
  EXPECT_EQ(d.loc.str(), "v.yaml:4:36");
  EXPECT_NE(d.message.find("did you mean 'image'?"), std::string::npos);
}

TEST_F(Build, ReportsEveryProblemAtOnce) {
  try {
    build("nodes:\n  a: { type: nope.x }\n  b: { type: test.counter, params: { count: x } }\n");
    FAIL();
  } catch (const GraphError& e) {
    EXPECT_EQ(e.diagnostics.size(), 2u);
  }
}

}  // namespace
}  // namespace skygraph::engine
