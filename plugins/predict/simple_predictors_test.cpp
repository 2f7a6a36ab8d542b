#include <gtest/gtest.h>

#include <skygraph/harness.hpp>

#include "simple_predictors.hpp"

namespace skygraph::predict {
namespace {

Target walker(float x, float y, double dir, bool present = true, int missing = 0) {
  Target t;
  t.present = present, t.missing = missing;
  t.body = cv::RotatedRect({x, y}, {110, 53}, 90);
  t.head = Circle{{x + 11, y}, 22, 1};
  t.direction_deg = dir;
  return t;
}

TEST(ConstantVelocity, ExtrapolatesTheAverageStepWhileLostThenStops) {
  Harness<ConstantVelocityPredictor> p("max_predict: 3");
  for (int i = 0; i < 6; ++i) p.push(ConstantVelocityPredictor::kTarget, walker(100.f + 5 * i, 50, 10 + i)).tick();
  EXPECT_NEAR(p.last(ConstantVelocityPredictor::kPrediction)->position.x, 130, 1e-3);  // 125 + 5
  EXPECT_NEAR(p.last(ConstantVelocityPredictor::kPrediction)->direction_deg, 16, 1e-6);
  for (int m = 1; m <= 5; ++m) p.push(ConstantVelocityPredictor::kTarget, walker(0, 0, 0, false, m)).tick();
  const Target* t = p.last(ConstantVelocityPredictor::kOut);
  EXPECT_FALSE(t->present);
  EXPECT_NEAR(t->body.center.x, 125 + 5 * 3, 1e-3);  // three lost frames extrapolated, then held
  EXPECT_NEAR(t->head.center.x, t->body.center.x + 11, 1e-3);
  EXPECT_TRUE(p.last(ConstantVelocityPredictor::kPrediction)->predicted_only);
}

TEST(NoPrediction, HoldsTheLastPositionSeen) {
  Harness<NoPredictor> p;
  for (int i = 0; i < 4; ++i) p.push(NoPredictor::kTarget, walker(100.f + 5 * i, 50, 30)).tick();
  p.push(NoPredictor::kTarget, walker(0, 0, 0, false, 1)).tick();
  EXPECT_FALSE(p.last(NoPredictor::kOut)->present);
  EXPECT_EQ(p.last(NoPredictor::kOut)->body.center, cv::Point2f(115, 50));
  EXPECT_EQ(p.last(NoPredictor::kPrediction)->position, cv::Point2f(115, 50));
  EXPECT_EQ(p.last(NoPredictor::kPrediction)->velocity, cv::Point2f(0, 0));
}

}  // namespace
}  // namespace skygraph::predict
