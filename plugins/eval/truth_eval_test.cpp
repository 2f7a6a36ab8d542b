#include <gtest/gtest.h>

#include <skygraph/harness.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "truth_eval.hpp"

namespace skygraph::eval {
namespace {

GroundTruth truth(float x, bool visible = true, bool moving = true, double dir = 0) {
  GroundTruth g;
  PersonTruth p;
  p.person_id = 1;
  p.is_target = true;
  p.visible = visible;
  p.moving = moving;
  p.head = Circle{{x + 11, 100}, 20, 1};
  p.body = cv::RotatedRect({x, 100}, {110, 53}, 90);
  p.direction_deg = dir;
  g.people.push_back(p);
  PersonTruth other = p;  // someone else in the same shirt, 200 px away
  other.person_id = 2;
  other.is_target = false;
  other.head.center.x += 200;
  other.body.center.x += 200;
  g.people.push_back(other);
  return g;
}

Target answer(float x, double dir = 0) {
  Target t;
  t.present = true;
  t.head = Circle{{x + 11, 100}, 20, 1};
  t.body = cv::RotatedRect({x, 100}, {110, 53}, 90);
  t.direction_deg = dir;
  return t;
}

TEST(TruthEval, TheDesignsProtocol) {
  const auto d = std::filesystem::temp_directory_path() / ("skygraph_eval_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  RunInfo run;
  run.out_dir = d;
  {
    Harness<TruthEval> e("{ label: unit }", run);
    e.push(TruthEval::kTruth, truth(100)).push(TruthEval::kTarget, answer(100, 5)).tick();     // all three succeed
    e.push(TruthEval::kTruth, truth(100)).push(TruthEval::kTarget, answer(115, 12)).tick();    // head within 20 px, IoU ok, dir 12 off
    e.push(TruthEval::kTruth, truth(100)).push(TruthEval::kTarget, answer(300)).tick();        // on the other person
    e.push(TruthEval::kTruth, truth(100)).tick();                                              // nothing reported
    e.push(TruthEval::kTruth, truth(100, false)).push(TruthEval::kTarget, answer(300)).tick(); // not visible: not counted
    e.push(TruthEval::kTruth, truth(100, true, false)).push(TruthEval::kTarget, answer(100, 90)).tick();  // standing: no direction
    const auto& c = e.node().counts();
    EXPECT_EQ(c.frames, 5);
    EXPECT_EQ(c.head, 3);
    EXPECT_EQ(c.tracking, 3);
    EXPECT_EQ(c.moving, 4);
    EXPECT_EQ(c.direction, 1);
  }
  std::ifstream j(d / "metrics.json");
  std::stringstream ss;
  ss << j.rdbuf();
  EXPECT_NE(ss.str().find("\"tracking_sr\": 0.6"), std::string::npos) << ss.str();
  EXPECT_NE(ss.str().find("\"direction_sr\": 0.25"), std::string::npos) << ss.str();
  std::filesystem::remove_all(d);
}

// diagnosis.csv: which stage still had the target, and the first that lost it.
TEST(TruthEval, DiagnosisNamesTheFirstStageThatLostTheTarget) {
  const auto d = std::filesystem::temp_directory_path() / ("skygraph_diag_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  RunInfo run;
  run.out_dir = d;
  auto region = [](cv::Point2f c) {
    BodyRegion r;
    r.box = cv::RotatedRect(c, {40, 40}, 0);
    return r;
  };
  Circles on, off;
  on.items.push_back(Circle{{111, 100}, 20, 1});
  off.items.push_back(Circle{{400, 300}, 20, 1});
  const Target lost;  // present = false
  {
    Harness<TruthEval> e("", run);
    // 1: no head candidate on the target, no model yet: lost at the head detector.
    e.push(TruthEval::kTruth, truth(100)).push(TruthEval::kHeads, off).tick();
    // 2: a head, but no clothes model yet: clothes.
    e.push(TruthEval::kTruth, truth(100)).push(TruthEval::kHeads, on).tick();
    // 3: the model is taken from the look-alike 200 px away: clothes, even with a head on the target.
    e.push(TruthEval::kTruth, truth(100)).push(TruthEval::kHeads, on).push(TruthEval::kClothes, region({300, 100})).tick();
    // 4: a model from the target; the trackers hold it, labelling picks someone else, redetection too: labelling.
    e.push(TruthEval::kTruth, truth(100)).push(TruthEval::kClothes, region({100, 100}))
        .push(TruthEval::kHeadTrack, region({111, 100})).push(TruthEval::kBodyTrack, region({100, 100}))
        .push(TruthEval::kExist, answer(100)).push(TruthEval::kPerson, answer(300)).push(TruthEval::kRedetect, answer(300)).tick();
    // 5: the head tracker slid off: head_tracker, whatever came after.
    e.push(TruthEval::kTruth, truth(100)).push(TruthEval::kHeadTrack, region({160, 100})).push(TruthEval::kBodyTrack, region({100, 100}))
        .push(TruthEval::kExist, lost).push(TruthEval::kPerson, lost).push(TruthEval::kRedetect, lost).tick();
    // 6: everything right up to redetection, the final answer wrong: final.
    e.push(TruthEval::kTruth, truth(100)).push(TruthEval::kHeadTrack, region({111, 100})).push(TruthEval::kBodyTrack, region({100, 100}))
        .push(TruthEval::kExist, answer(100)).push(TruthEval::kPerson, answer(100)).push(TruthEval::kRedetect, answer(100))
        .push(TruthEval::kTarget, answer(300)).tick();
    // 7: all good.
    e.push(TruthEval::kTruth, truth(100)).push(TruthEval::kTarget, answer(100)).tick();
    // 8: every stage on the right person, the final box twice the person's: body_box, not labelling.
    Target wide = answer(100);
    wide.body.size = {220, 106};
    e.push(TruthEval::kTruth, truth(100)).push(TruthEval::kHeadTrack, region({111, 100})).push(TruthEval::kBodyTrack, region({100, 100}))
        .push(TruthEval::kExist, wide).push(TruthEval::kPerson, wide).push(TruthEval::kRedetect, wide).push(TruthEval::kTarget, wide).tick();
    // 9: the right person, a box of their size 70 px off along their shoulders: body_box, not its size.
    Target off_box = answer(100);
    off_box.body.center.y += 70;
    e.push(TruthEval::kTruth, truth(100)).push(TruthEval::kTarget, off_box).tick();
    // 10: twice their size, written the other way round (height the long side at 0 deg): its size alone.
    Target turned = answer(100);
    turned.body = cv::RotatedRect({100, 100}, {106, 220}, 0);
    e.push(TruthEval::kTruth, truth(100)).push(TruthEval::kTarget, turned).tick();
  }
  const CsvFile t = read_csv(d / "diagnosis.csv");
  ASSERT_EQ(t.header, (std::vector<std::string>{"frame", "head", "clothes", "head_tracker", "body_tracker", "existence",
                                                 "labelling", "redetection", "final", "body_box", "lost_at", "body_scale",
                                                 "size_alone"}));
  ASSERT_EQ(t.rows.size(), 10u);
  std::vector<std::string> lost_at, scale, alone;
  for (const auto& r : t.rows) lost_at.push_back(r.fields[10]), scale.push_back(r.fields[11]), alone.push_back(r.fields[12]);
  EXPECT_EQ(lost_at, (std::vector<std::string>{"head", "clothes", "clothes", "labelling", "head_tracker", "final", "", "body_box",
                                               "body_box", "body_box"}));
  // Only where the final answer is on the right person; 1 only for a box its size alone lost.
  EXPECT_EQ(scale, (std::vector<std::string>{"", "", "", "", "", "", "1.000", "2.000", "1.000", "2.000"}));
  EXPECT_EQ(alone, (std::vector<std::string>{"", "", "", "", "", "", "0", "1", "0", "1"}));
  EXPECT_EQ(t.rows[7].fields[6], "1");  // labelling had the right person
  EXPECT_EQ(t.rows[7].fields[8], "1");  // so did the final answer
  EXPECT_EQ(t.rows[7].fields[9], "0");  // its box did not overlap theirs
  EXPECT_EQ(t.rows[3].fields[1], "");   // heads not connected that frame
  EXPECT_EQ(t.rows[3].fields[2], "1");  // the model is the target's
  EXPECT_EQ(t.rows[3].fields[6], "0");
  std::filesystem::remove_all(d);
}

TEST(TruthEval, Iou) {
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {0, 0, 10, 10}), 1);
  EXPECT_NEAR(iou({0, 0, 10, 10}, {5, 0, 10, 10}), 50.0 / 150.0, 1e-6);
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {20, 20, 5, 5}), 0);
}

}  // namespace
}  // namespace skygraph::eval
