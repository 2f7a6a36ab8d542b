#include "cli/sweep.hpp"

#include <gtest/gtest.h>

#include <skygraph/node.hpp>

namespace skygraph::cli {
namespace {

using Values = std::vector<std::string>;

TEST(Sweep, ListsAndRangesBothEndsIn) {
  EXPECT_EQ(parse_sweep("heads.votes=20,30,40").values, (Values{"20", "30", "40"}));
  EXPECT_EQ(parse_sweep("heads.votes=20,30,40").key, "heads.votes");
  EXPECT_EQ(parse_sweep("heads.edges=grey,lab").values, (Values{"grey", "lab"}));
  // A range with a step that is not exact in binary still ends on its end, written short.
  EXPECT_EQ(parse_sweep("body.learn_size=0:0.3:0.1").values, (Values{"0", "0.1", "0.2", "0.3"}));
  EXPECT_EQ(parse_sweep("heads.votes=10:25:5").values, (Values{"10", "15", "20", "25"}));
  EXPECT_EQ(parse_sweep("heads.votes=10:24:5").values, (Values{"10", "15", "20"}));
  EXPECT_EQ(parse_sweep("heads.votes=7:7:1").values, (Values{"7"}));
  // A value that holds a colon but a comma too is a list (a path, a time).
  EXPECT_EQ(parse_sweep("cam.at=1:2,3:4").values, (Values{"1:2", "3:4"}));
}

TEST(Sweep, BadFlagsNameThemselvesAndWhy) {
  auto why = [](const std::string& flag) {
    try {
      parse_sweep(flag);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(why("heads.votes"), "--sweep heads.votes: expected node.param=v1,v2,... or node.param=from:to:step");
  EXPECT_EQ(why("votes=1,2"), "--sweep votes=1,2: the key must be node.param");
  EXPECT_EQ(why("heads.votes=1:3"), "--sweep heads.votes=1:3: a range is from:to:step, three numbers");
  EXPECT_EQ(why("heads.votes=1:3:0"), "--sweep heads.votes=1:3:0: a range's step must be > 0");
  EXPECT_EQ(why("heads.votes=3:1:1"), "--sweep heads.votes=3:1:1: a range's end is below its start");
  EXPECT_EQ(why("heads.votes=0:1e9:1"), "--sweep heads.votes=0:1e9:1: more than 10000 values");
  EXPECT_EQ(why("heads.votes=1,,2"), "--sweep heads.votes=1,,2: an empty value");
  EXPECT_EQ(why("heads.votes=1,2,"), "--sweep heads.votes=1,2,: an empty value");
  EXPECT_EQ(why("heads.votes="), "--sweep heads.votes=: no values");
  EXPECT_EQ(why("heads.votes=2,2"), "--sweep heads.votes=2,2: the value 2 twice");
}

TEST(Sweep, AxesMultiplyTheFirstSlowest) {
  const auto g = sweep_grid({parse_sweep("a.x=1,2"), parse_sweep("b.y=p,q,r")});
  ASSERT_EQ(g.size(), 6u);
  EXPECT_EQ(label(g[0]), "a.x=1,b.y=p");
  EXPECT_EQ(label(g[2]), "a.x=1,b.y=r");
  EXPECT_EQ(label(g[3]), "a.x=2,b.y=p");
  EXPECT_EQ(as_sets(g[5]), (Values{"a.x=2", "b.y=r"}));
  ASSERT_EQ(sweep_grid({}).size(), 1u);  // no axes: the graph as it is
  EXPECT_TRUE(sweep_grid({})[0].empty());
  EXPECT_THROW(sweep_grid({parse_sweep("a.x=1"), parse_sweep("a.x=2")}), Error);
}

TEST(Sweep, IdentityIsTheTextsAndOnlyIts) {
  EXPECT_EQ(identity(""), "cbf29ce484222325");  // FNV-1a's offset basis
  EXPECT_EQ(identity("a"), "af63dc4c8601ec8c");  // the published FNV-1a 64 value of "a"
  EXPECT_EQ(identity("graph: x\n"), identity("graph: x\n"));
  EXPECT_NE(identity("graph: x\n"), identity("graph: y\n"));
}

}  // namespace
}  // namespace skygraph::cli
