#include <gtest/gtest.h>

#include <skygraph/harness.hpp>
#include <skygraph/pixel_aspect.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "kalman.hpp"

namespace skygraph::predict {
namespace {

Target at(float x, float y, double dir, bool present = true, int missing = 0) {
  Target t;
  t.present = present;
  t.missing = missing;
  t.body = cv::RotatedRect({x, y}, {110, 53}, 90);
  t.head = Circle{{x + 11, y}, 22, 1};
  t.direction_deg = dir;
  return t;
}

TEST(Kalman, SeedsVelocityFromFiveFramesAndPredictsWhileLost) {
  Harness<KalmanPredictor> k;
  for (int i = 0; i < 5; ++i) k.push(KalmanPredictor::kTarget, at(100.f + 4 * i, 200.f - 2 * i, 10)).tick();
  // Seeded: velocity (4, -2) px/frame from the average change.
  EXPECT_NEAR(k.node().state()(3), 4, 1e-9);
  EXPECT_NEAR(k.node().state()(4), -2, 1e-9);
  for (int i = 5; i < 20; ++i) k.push(KalmanPredictor::kTarget, at(100.f + 4 * i, 200.f - 2 * i, 10)).tick();
  const Prediction* p = k.last(KalmanPredictor::kPrediction);
  ASSERT_NE(p, nullptr);
  EXPECT_NEAR(p->position.x, 100 + 4 * 20, 1.0);
  EXPECT_FALSE(p->predicted_only);
  // Lost for 5 frames: it keeps walking on the prediction.
  for (int i = 20; i < 25; ++i) k.push(KalmanPredictor::kTarget, at(0, 0, 0, false, i - 19)).tick();
  const Target* t = k.last(KalmanPredictor::kOut);
  EXPECT_FALSE(t->present);
  EXPECT_NEAR(t->body.center.x, 100 + 4 * 24, 2.0);
  EXPECT_NEAR(t->body.center.y, 200 - 2 * 24, 2.0);
  EXPECT_TRUE(k.last(KalmanPredictor::kPrediction)->predicted_only);
}

TEST(Kalman, AJumpIsTheTargetFoundAgainNotAVelocity) {
  // Standing still, then the chain finds it again 1.4 body lengths away (a redetection after
  // a tracker had slid onto something else): standing still there too.
  for (const char* params : {"{}", "{ gate_jump: 0 }"}) {
    SCOPED_TRACE(params);
    Harness<KalmanPredictor> k(params);
    for (int i = 0; i < 10; ++i) k.push(KalmanPredictor::kTarget, at(100, 200, 10)).tick();
    k.push(KalmanPredictor::kTarget, at(250, 200, 10)).tick();
    const Prediction* p = k.last(KalmanPredictor::kPrediction);
    ASSERT_NE(p, nullptr);
    if (std::string(params) == "{}") {
      EXPECT_NEAR(k.last(KalmanPredictor::kOut)->body.center.x, 250, 1e-3);  // taken where it was found
      EXPECT_NEAR(p->velocity.x, 0, 1e-3);  // not walking off at the jump's speed
      // Lost right after: the prediction stays where it was found.
      for (int i = 0; i < 5; ++i) k.push(KalmanPredictor::kTarget, at(0, 0, 0, false, i + 1)).tick();
      EXPECT_NEAR(k.last(KalmanPredictor::kOut)->body.center.x, 250, 1e-3);
    } else {
      EXPECT_GT(p->velocity.x, 10);  // the study's filter: the jump became a walk
    }
  }
}

TEST(Kalman, AnglesWrapAcrossZero) {
  Harness<KalmanPredictor> k;
  double dir = 350;
  for (int i = 0; i < 30; ++i, dir += 2) k.push(KalmanPredictor::kTarget, at(100, 100, wrap360(dir))).tick();
  const double out = k.last(KalmanPredictor::kOut)->direction_deg;
  EXPECT_GE(out, 0);
  EXPECT_LT(out, 360);
  EXPECT_LT(std::abs(wrap180(out - wrap360(dir - 2))), 15) << out;  // behind the turn, not dragged through 180
}

TEST(Kalman, OneWildDirectionIsIgnoredAPersistentOneIsATurn) {
  Harness<KalmanPredictor> k;  // defaults: gate 25 deg, 3 frames
  int i = 0;
  for (; i < 20; ++i) k.push(KalmanPredictor::kTarget, at(100.f + 3 * i, 100, 90)).tick();
  k.push(KalmanPredictor::kTarget, at(100.f + 3 * i++, 100, 270)).tick();  // the head test flipped once
  EXPECT_LT(std::abs(wrap180(k.last(KalmanPredictor::kOut)->direction_deg - 90)), 2);
  for (int n = 0; n < 3; ++n) k.push(KalmanPredictor::kTarget, at(100.f + 3 * i++, 100, 180)).tick();
  // Three in a row beyond the gate: the target really turned, adopted at once rather than
  // crawling there through the heavy angle filter.
  EXPECT_LT(std::abs(wrap180(k.last(KalmanPredictor::kOut)->direction_deg - 180)), 2);
  // Below the gate the filter averages: a 20 deg step moves it only part of the way at first.
  k.push(KalmanPredictor::kTarget, at(100.f + 3 * i++, 100, 200)).tick();
  const double d = k.last(KalmanPredictor::kOut)->direction_deg;
  EXPECT_GT(d, 180.5);
  EXPECT_LT(d, 199);
}

// A walker turns sharply and walks straight on: the filter catches up with the turn (the
// gate restarts it) and stops with it, where a constant turn rate carries on past the end.
TEST(Kalman, ATurnThatEndsIsNotCarriedOn) {
  struct Response {
    double overshoot = 0;
    int settled = -1;  // frames after the turn's end until within 5 deg for good
  };
  auto run = [](const std::string& params) {
    Harness<KalmanPredictor> k(params);
    Response r;
    double dir = 90;
    int i = 0;
    auto step = [&] {
      k.push(KalmanPredictor::kTarget, at(100.f + 3 * i++, 100, dir)).tick();
      return wrap180(k.last(KalmanPredictor::kOut)->direction_deg - dir);
    };
    for (int n = 0; n < 20; ++n) step();
    for (int n = 0; n < 10; ++n) dir += 6, step();  // 60 deg in a third of a second
    for (int n = 0; n < 30; ++n) {
      const double e = step();
      r.overshoot = std::max(r.overshoot, e);
      if (std::abs(e) > 5) r.settled = -1;
      else if (r.settled < 0) r.settled = n;
    }
    return r;
  };
  const Response ours = run("");
  EXPECT_GE(ours.settled, 0);
  EXPECT_LE(ours.settled, 4);
  EXPECT_LT(ours.overshoot, 3);
  const Response constant = run("turn_damping: 1");
  EXPECT_GT(constant.overshoot, ours.overshoot + 3) << constant.overshoot;
}

// A walker heading up-right at 30 deg whose measured shoulder line swings +-25 deg with the
// arms: the box comes out square to the filtered direction (OpenCV's clockwise angle: -120),
// or, with orient_body off, as measured.
TEST(Kalman, TheBodyBoxIsSquareToTheFilteredDirection) {
  for (const bool orient : {true, false}) {
    Harness<KalmanPredictor> k(orient ? "{}" : "{ orient_body: false }");
    double worst = 0;
    for (int i = 0; i < 30; ++i) {
      Target t = at(100 + 3.f * i, 100 - 1.7f * i, 30);
      const float swing = (i % 2 ? 25.f : -25.f);
      t.body = cv::RotatedRect(t.body.center, t.body.size, -120.f + swing);
      k.push(KalmanPredictor::kTarget, t).tick();
      const Target* out = k.last(KalmanPredictor::kOut);
      ASSERT_NE(out, nullptr);
      if (i >= 10) worst = std::max(worst, std::abs(wrap180(out->body.angle + 120.0)));
      EXPECT_EQ(out->body.size, t.body.size);
    }
    if (orient) {
      EXPECT_LT(worst, 2) << "the box turned with the measured swing";
    } else {
      EXPECT_NEAR(worst, 25, 0.01) << "orient_body: false passes the measured angle on";
    }
  }
}

// The same walker on a stretched picture (pixel aspect 0.75): the shoulder line is square to
// the direction on the ground, not in the picture, and the box keeps its ground size.
TEST(Kalman, OnAStretchedPictureTheBoxIsSquareOnTheGround) {
  Harness<KalmanPredictor> k;
  const double shoulders = -wrap180(image_direction_across(30, 0.75) + 180);  // OpenCV's clockwise angle
  const cv::Size2f ground(110, 53);
  for (int i = 0; i < 30; ++i) {
    Target t = at(100 + 3.f * i, 100 - 1.3f * i, 30);
    t.pixel_aspect = 0.75;
    t.body = cv::RotatedRect(t.body.center, image_size(ground, shoulders + (i % 2 ? 20 : -20), 0.75),
                             float(shoulders + (i % 2 ? 20 : -20)));
    k.push(KalmanPredictor::kTarget, t).tick();
    const Target* out = k.last(KalmanPredictor::kOut);
    ASSERT_NE(out, nullptr);
    if (i < 10) continue;
    EXPECT_LT(std::abs(wrap180(out->body.angle - shoulders)), 2) << i;
    const cv::Size2f g = square_size(out->body, 0.75);
    EXPECT_NEAR(g.width, 110, 0.5) << i;
    EXPECT_NEAR(g.height, 53, 0.5) << i;
  }
  EXPECT_GT(std::abs(wrap180(shoulders + 120)), 5) << "the stretch bends the shoulder line off the picture's square";
}

TEST(Kalman, StaysFiniteWhateverComesIn) {
  Harness<KalmanPredictor> k;
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < 10; ++i) k.push(KalmanPredictor::kTarget, at(10.f * i, 5, 0)).tick();
  k.push(KalmanPredictor::kTarget, at(nan, inf, nan)).tick();
  k.push(KalmanPredictor::kTarget, at(1e30f, -1e30f, 1e300)).tick();
  for (int i = 0; i < 10; ++i) k.push(KalmanPredictor::kTarget, at(0, 0, 0, false, i + 1)).tick();
  EXPECT_TRUE(k.node().state().allFinite());
  const double d = k.last(KalmanPredictor::kOut)->direction_deg;
  EXPECT_TRUE(d >= 0 && d < 360) << d;
}

TEST(Kalman, Wrap) {
  EXPECT_DOUBLE_EQ(wrap360(-10), 350);
  EXPECT_DOUBLE_EQ(wrap360(725), 5);
  EXPECT_DOUBLE_EQ(wrap180(190), -170);
  EXPECT_DOUBLE_EQ(wrap180(-180), -180);
}

}  // namespace
}  // namespace skygraph::predict
