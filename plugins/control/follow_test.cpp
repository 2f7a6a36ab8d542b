#include <gtest/gtest.h>

#include <skygraph/harness.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "follow.hpp"

namespace skygraph::control {
namespace {

using F = FollowController;

Target at(float x, float y, double dir, int missing = 0) {
  Target t;
  t.present = missing == 0, t.missing = missing;
  t.body = cv::RotatedRect({x, y}, {110, 53}, 0);
  t.head = Circle{{x, y - 11}, 22, 1};
  t.direction_deg = dir;
  return t;
}

DroneState flying(double alt = 3.0) {
  DroneState s;
  s.flying = true, s.altitude_m = alt, s.battery_pct = 80;
  return s;
}

const Command& step(Harness<F>& h, const Target& t, const DroneState& s, const Prediction* p = nullptr) {
  h.push(F::kTarget, t).push(F::kState, s);
  if (p) h.push(F::kPrediction, *p);
  h.tick();
  return *h.last(F::kCommand);
}

TEST(Follow, TakesOffThenHoldsCentresAndRotates) {
  Harness<F> h;
  DroneState ground;
  EXPECT_EQ(step(h, at(320, 240, 90), ground).action, Command::Action::takeoff);
  EXPECT_EQ(step(h, at(320, 240, 90), flying()).state, "hover");
  // Target to the right and behind (below the centre): roll right, pitch back.
  Command c;
  for (int i = 0; i < 10; ++i) c = step(h, at(520, 400, 90), flying());
  EXPECT_EQ(c.state, "center");
  EXPECT_GT(c.roll, 0.05);  // 0.9 m off: a little above the minimum lateral speed
  EXPECT_GT(c.pitch, 0);    // 0.73 m: the smallest stick that moves it
  // Walking left (180 deg, counter-clockwise of forward): yaw counter-clockwise (negative).
  for (int i = 0; i < 10; ++i) c = step(h, at(320, 240, 180), flying());
  EXPECT_EQ(c.state, "rotate");
  EXPECT_LT(c.yaw, -0.02);
  // Small errors stay inside Th_p / Th_theta: hover.
  for (int i = 0; i < 20; ++i) c = step(h, at(330, 235, 100), flying());
  EXPECT_EQ(c.state, "hover");
  EXPECT_EQ(c.action, Command::Action::hover);
}

// The drone yawing clockwise at 60 deg/s swings a standing target ahead of it leftwards in the
// picture: that is the drone's turn, not a walk to feed forward. A target moving the same way
// while the drone holds its heading is a walk.
TEST(Follow, ADronesTurnIsNotTheTargetsWalk) {
  auto fly = [](double yaw_per_tick, cv::Point2f velocity) {
    Harness<F> h("ground_track: false");  // the image's velocity (the ground track has its own test)
    DroneState s = flying();
    Prediction p;
    p.position = {320, 120}, p.velocity = velocity;
    Command c;
    for (int i = 0; i < 20; ++i, s.yaw_deg += yaw_per_tick) c = step(h, at(320, 120, 90), s, &p);
    return c.roll;
  };
  // 60 deg/s at 0.55 m ahead (3 m up): 0.57 m/s to the left, 4.2 px per frame. Seen while
  // turning, it is a target standing still: the same sticks as for one seen still, not turning.
  const cv::Point2f swing(-4.2f, 0);
  EXPECT_NEAR(fly(2.0, swing), fly(0.0, {0, 0}), 0.02);
  EXPECT_LT(fly(0.0, swing), fly(0.0, {0, 0}) - 0.04);  // the same image motion without a turn: a walk
}

TEST(Follow, KeepsPaceWithAWalkerItIsAlreadyMatching) {
  // Flying forward at 2 m/s with the walker centred and still in the image: the walker walks
  // at 2 m/s too. Feeding the drone's own velocity forward keeps the pace; without it the
  // controller sees no error and no motion and brakes (and lags behind).
  DroneState s = flying();
  s.vx_mps = 2.0;
  Prediction still;
  still.position = {320, 240};
  Harness<F> with("{ feed_forward: 1, ground_track: false }"), without("{ feed_forward: 1, ground_track: false, add_own_velocity: false, speed_headroom: 0 }");
  Harness<F> ground("feed_forward: 1");  // the ground track: odometry moves 2 m/s, the walker stays under it
  Command a, b;
  Command g;
  for (int i = 0; i < 10; ++i)
    a = step(with, at(320, 240, 90), s, &still), b = step(without, at(320, 240, 90), s, &still), g = step(ground, at(320, 240, 90), s);
  EXPECT_LT(a.pitch, -0.05) << "forward (pitch negative): it wants the walker's 2 m/s (feed_forward 1)";
  EXPECT_LT(g.pitch, -0.05) << "the ground track sees the same 2 m/s walk";
  EXPECT_EQ(g.roll, 0);
  EXPECT_EQ(a.roll, 0);
  // (speed_headroom 0: a 2 m/s walker would also make it climb, FollowHigher, and a climb is no hover.)
  EXPECT_EQ(b.action, Command::Action::hover) << "without the drone's own velocity it wants to stand still: the hold brakes";
  // The study's open loop: 1 m/s forward (feed_forward 0.5) is stick 0.062 on eq. 37's curve; without, nothing.
  Harness<F> open("{ speed_loop: false, feed_forward: 0.5, ground_track: false }"),
      open_without("{ speed_loop: false, add_own_velocity: false, ground_track: false }");
  for (int i = 0; i < 10; ++i) a = step(open, at(320, 240, 90), s, &still), b = step(open_without, at(320, 240, 90), s, &still);
  EXPECT_NEAR(a.pitch, -F::stick(1.0, 0.8206, 5, 0.02), 1e-6);
  EXPECT_EQ(b.pitch, 0);
}

// Lost for good (N >= th_n), the search looks where he was going: the ground track's last
// expected place, reached and then held, not the spot where the chase gave up.
TEST(Follow, TheSearchFliesToWhereTheWalkerWasGoing) {
  auto search = [](const std::string& params) {
    Harness<F> h(params);
    DroneState s = flying();
    s.vx_mps = s.vy_mps = 0;
    // Seen for 0.5 s walking right at 1 m/s (220 px/s at 3 m: 0.97 x 3 m over 640 px).
    for (int i = 0; i < 15; ++i) step(h, at(320 + 7.33f * float(i), 240, 0), s);
    std::vector<Command> out;
    double x = 0;  // how far right the drone has flown (m): a drone that flies 2 m/s per stick at once
    for (int m = 1; m < 200; ++m) {
      const Command& c = step(h, at(0, 0, 0, m), s);
      out.push_back(c);
      s.vy_mps = 2.0 * c.roll, x += s.vy_mps / 30;
    }
    return std::make_pair(out, x);
  };
  const auto [track, x] = search("{ th_n: 5, search_frames: 400 }");
  ASSERT_EQ(track[10].state, "search");
  EXPECT_GT(track[10].roll, 0.05) << "towards where he walked";
  EXPECT_EQ(track.back().action, Command::Action::hover) << "over the place: the firmware holds";
  // He was last seen 0.5 m right and expected to walk on for 2 s (max_gap_s): 2.5 m.
  EXPECT_NEAR(x, 2.5, 0.3);
  const auto [further, x4] = search("{ th_n: 5, search_frames: 400, track_horizon: 4 }");
  EXPECT_NEAR(x4, 4.5, 0.3) << "walking on for track_horizon 4 s";
  const auto [image, x0] = search("{ th_n: 5, search_frames: 400, ground_track: false }");
  EXPECT_EQ(image[10].action, Command::Action::hover) << "no ground track: the study's hover";
}

TEST(Follow, ChasesThePredictionThenRisesSearchesAndLands) {
  Harness<F> h("{ th_n: 5, search_frames: 3, max_rises: 2, rise_step: 0.5, ground_track: false }");
  step(h, at(320, 240, 90), flying());
  Prediction p;
  p.position = {100, 240};  // the target went off to the left
  p.predicted_only = true;
  Command c;
  for (int m = 1; m < 5; ++m) {
    c = step(h, at(0, 0, 90, m), flying(), &p);
    EXPECT_EQ(c.state, "chase");
  }
  EXPECT_LT(c.roll, 0);  // towards the prediction
  // N >= th_n: look around at this height first (search_frames), ...
  EXPECT_EQ(step(h, at(0, 0, 90, 5), flying(), &p).state, "search");
  EXPECT_EQ(step(h, at(0, 0, 90, 6), flying(), &p).state, "search");
  // ... then climb a step, look again, and so on.
  double alt = 3.0;
  int n = 8;
  std::vector<std::string> seen;
  for (int i = 0; i < 200 && c.action != Command::Action::land; ++i) {
    c = step(h, at(0, 0, 90, n++), flying(alt));
    if (seen.empty() || seen.back() != c.state) seen.push_back(c.state);
    if (c.state == "rise") {
      EXPECT_GE(c.gaz, 0);
      alt += c.gaz * 1.0 / 30;  // a drone that climbs 1 m/s at full gaz, ticks at 30 Hz
    }
  }
  EXPECT_EQ(c.action, Command::Action::land);
  EXPECT_LE(alt, 3.0 + 2 * 0.5 + 0.1);  // never more than max_rises steps up
  EXPECT_EQ(seen, (std::vector<std::string>{"rise", "search", "rise", "search", "land"}));
  // Once landing it stays landing; on the ground it does not take off again.
  EXPECT_EQ(step(h, at(320, 240, 90), flying(alt)).action, Command::Action::land);
  EXPECT_EQ(step(h, at(320, 240, 90), DroneState{}).state, "landed");
}

// The ground track (ground_track, default): a drone flying and turning sees a standing target
// move in its picture; on the ground he stands still. A walker's ground velocity is his walk.
TEST(GroundTrack, StandsStillWhileTheDroneFliesAndTurnsAndWalksWhenHeWalks) {
  auto body = [](cv::Point2d g, double yaw) {  // ground -> body (x right, y back), yaw clockwise
    return cv::Point2d(std::cos(yaw) * g.x + std::sin(yaw) * g.y, -std::sin(yaw) * g.x + std::cos(yaw) * g.y);
  };
  for (cv::Point2d walk : {cv::Point2d(0, 0), cv::Point2d(0.8, -0.6)}) {
    GroundTrack g;
    cv::Point2d drone(0, 0), person(2, 1);
    const cv::Point2d drone_v_ground(0.7, 1.2);  // m/s
    double yaw = 0.3, t = 0;
    const double dt = 1.0 / 25, turn = 0.5;  // rad/s
    for (int i = 0; i < 40; ++i, t += dt) {
      g.observe(t, body(person - drone, yaw), yaw);
      g.move(body(drone_v_ground, yaw), yaw, dt);  // what navdata reports: the body-frame speed
      drone += drone_v_ground * dt, person += walk * dt, yaw += turn * dt;
    }
    EXPECT_NEAR(g.velocity().x, walk.x, 0.05);
    EXPECT_NEAR(g.velocity().y, walk.y, 0.05);
    ASSERT_TRUE(g.tracking(t + 1));
    // Lost for a second: he is expected where his walk takes him, from where the drone is then.
    const cv::Point2d expect = body(person + walk - drone - drone_v_ground, yaw);
    for (int i = 0; i < 26; ++i) g.move(body(drone_v_ground, yaw), yaw, 1.0 / 26);
    const cv::Point2d got = g.offset_at(t + 1, yaw);
    EXPECT_NEAR(got.x, expect.x, 0.1) << walk;
    EXPECT_NEAR(got.y, expect.y, 0.1) << walk;
    EXPECT_FALSE(g.tracking(t + 3)) << "predicted for max_gap_s at most";
  }
}

// A walker who outran the drone (lost 3 s, beyond the 2 s the track expects him to walk on) and is
// seen again further along his line is the same track: his speed is known from the first new
// sighting (a new track knows none until its sightings span 0.2 s, and a chase on it stops). Seen
// anywhere else after the gap, or off his line within it, he starts a new track.
TEST(GroundTrack, AWalkerSeenAgainFurtherAlongHisLineKeepsHisSpeedAcrossTheGap) {
  const cv::Point2d walk(1.5, 0.5);  // m/s on the ground; the drone hovers at the origin, heading 0
  auto lost_then_seen = [&](cv::Point2d where_seen, double gap) {
    GroundTrack g;
    double t = 0;
    for (; t < 0.6; t += 1.0 / 30) g.observe(t, cv::Point2d(1, 0) + walk * t, 0);
    t += gap;
    g.observe(t, where_seen, 0);
    return g;
  };
  const double gap = 3.0;
  const GroundTrack on = lost_then_seen(cv::Point2d(1, 0) + walk * (0.6 + gap), gap);
  EXPECT_NEAR(on.velocity().x, walk.x, 0.1);
  EXPECT_NEAR(on.velocity().y, walk.y, 0.1);
  // He stopped where the horizon expected him: that was always the same track.
  const GroundTrack stopped = lost_then_seen(cv::Point2d(1, 0) + walk * (0.6 + 2.0), gap);
  EXPECT_NEAR(stopped.velocity().x, 0, 1e-9) << "one sighting since the gap, not along his walk: no speed yet";
  // Two metres off his line: someone else, a new track.
  const GroundTrack off = lost_then_seen(cv::Point2d(1, 0) + walk * (0.6 + gap) + cv::Point2d(-0.6, 1.8), gap);
  EXPECT_EQ(off.velocity(), cv::Point2d(0, 0));
  // Within the horizon nothing changes: 1 m from where he is expected is the limit, as before.
  const GroundTrack soon = lost_then_seen(cv::Point2d(1, 0) + walk * (0.6 + 1.0) + cv::Point2d(0, 1.5), 1.0);
  EXPECT_EQ(soon.velocity(), cv::Point2d(0, 0));
  // The speed across the gap holds while new sightings come, until they span the window alone.
  GroundTrack g = lost_then_seen(cv::Point2d(1, 0) + walk * (0.6 + gap), gap);
  double t = 0.6 + gap;
  for (int i = 1; i <= 30; ++i) {
    t += 1.0 / 30;
    g.observe(t, cv::Point2d(1, 0) + walk * t, 0);
    ASSERT_NEAR(g.velocity().x, walk.x, 0.1) << "sighting " << i << " after the gap";
  }
}

// Lost after walking left across the picture: the chase goes left, where he walks, even when the
// image's Kalman prediction (dragged by the drone's own motion) says right.
TEST(Follow, AChaseGoesWhereTheLostWalkerWalks) {
  Harness<F> h("{ th_angle: 180 }");
  Command c;
  for (int i = 0; i < 20; ++i) c = step(h, at(320.f - 4 * float(i), 240, 180), flying());
  Prediction wrong;
  wrong.position = {500, 240}, wrong.velocity = {6, 0}, wrong.predicted_only = true;
  for (int m = 1; m < 10; ++m) c = step(h, at(0, 0, 180, m), flying(), &wrong);
  EXPECT_EQ(c.state, "chase");
  EXPECT_LT(c.roll, -0.05);
}

// Chasing a lost walker, the drone wants his whole speed on top of closing the gap: his track no
// longer moves with the drone, so nothing feeds back; half of it (feed_forward's share while he is
// seen) leaves it falling behind him.
TEST(Follow, AChaseKeepsTheLostWalkersWholePace) {
  auto chase_speed = [](const std::string& params) {
    Harness<F> h(params);
    DroneState s = flying();
    s.vx_mps = s.vy_mps = 0;
    // Seen for 0.5 s walking right at 1 m/s (220 px/s at 3 m), then lost; the drone flies 1 m/s.
    Command c;
    for (int i = 0; i < 15; ++i) c = step(h, at(320 + 7.33f * float(i), 240, 0), s);
    s.vy_mps = 1.0;
    for (int m = 1; m < 4; ++m) c = step(h, at(0, 0, 0, m), s);
    EXPECT_EQ(c.state, "chase");
    return c.vy_mps;  // the wanted speed to the right
  };
  const double whole = chase_speed("{ th_angle: 180, max_speed: 20 }"), half = chase_speed("{ th_angle: 180, max_speed: 20, chase_feed_forward: 0.5 }");
  EXPECT_NEAR(whole - half, 0.5, 0.1) << "the other half of his 1 m/s";
  EXPECT_GT(whole, 1.0) << "faster than he walks: he is ahead of it";
}

TEST(Follow, LandsOnLowBattery) {
  Harness<F> h;
  DroneState s = flying();
  s.battery_pct = 9;
  EXPECT_EQ(step(h, at(320, 240, 90), s).action, Command::Action::land);
}

TEST(Follow, StickCurveInvertsTheMeasuredMinimumSpeeds) {
  EXPECT_EQ(F::stick(0.2, 0.735, 5, 0.02), 0);  // below half the minimum: hold
  EXPECT_NEAR(F::stick(0.735, 0.735, 5, 0.02), 0.02, 1e-12);
  EXPECT_NEAR(F::stick(-5, 0.735, 5, 0.02), -1, 1e-12);
  EXPECT_NEAR(F::stick(100, 0.735, 5, 0.02), 1, 1e-12);
  EXPECT_EQ(F::stick(std::nan(""), 0.735, 5, 0.02), 0);
}

// The sticks slew per second of frame time, not per tick: a 15 Hz bottom stream reaches full stick
// as soon as a 30 Hz one (per tick it took twice as long: the sluggish profile's 15 pictures/s lost
// the walker in the first second).
TEST(Follow, SticksSlewAsFastPerSecondAtAnyPictureRate) {
  // A target 1.4 m off wants about half stick (approached at the brake's pace): how soon it is there.
  auto stick_after = [](double hz, float* first_step) -> double {
    Harness<F> h("{ max_step: 0.1 }");
    const cv::Mat image(480, 640, CV_8UC1, cv::Scalar(0));
    for (int i = 0; i < 100; ++i) {
      const double t = i / hz;
      h.push(F::kTarget, at(630, 240, 90)).push(F::kState, flying()).push(F::kFrame, Frame{image, i, t});
      h.tick();
      const float roll = h.last(F::kCommand)->roll;
      if (i == 1) *first_step = roll;
      if (i == 2) *first_step = roll - *first_step;  // one tick's change (the first tick has no interval yet)
      if (roll >= 0.4f) return t;
    }
    return INFINITY;
  };
  float step15 = 0, step30 = 0;
  const double t15 = stick_after(15, &step15), t30 = stick_after(30, &step30);
  EXPECT_NEAR(t15, t30, 1 / 15.0 + 1e-9) << "15 Hz: " << t15 << " s, 30 Hz: " << t30 << " s";
  EXPECT_LT(t30, 0.2);
  EXPECT_NEAR(step15, 0.2, 1e-4) << "a 15 Hz tick moves the stick twice as far";
  EXPECT_NEAR(step30, 0.1, 1e-4);
}

// Property: whatever comes in (NaN, inf, huge, negative), the sticks are finite, inside
// [-1, 1], and move by at most max_step per tick (at the 30 Hz ticks of a stream without frames).
TEST(Follow, AnyInputGivesBoundedRateLimitedSticks) {
  Harness<F> h("{ max_step: 0.1 }");
  std::mt19937 rng(123);
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> odd = {nan, inf, -inf, 1e30f, -1e30f, 0.f, 320.f, -5.f};
  auto pick = [&](float lo, float hi) {
    return rng() % 4 == 0 ? odd[rng() % odd.size()] : std::uniform_real_distribution<float>(lo, hi)(rng);
  };
  Command prev;
  for (int i = 0; i < 3000; ++i) {
    Target t = at(pick(-200, 900), pick(-200, 700), pick(-720, 720), int(rng() % 3 == 0 ? rng() % 100 : 0));
    DroneState s = flying(pick(-1, 12));
    s.flying = rng() % 50 != 0;
    s.battery_pct = pick(0, 100);
    Prediction p;
    p.position = {pick(-500, 1000), pick(-500, 1000)};
    p.velocity = {pick(-50, 50), pick(-50, 50)};
    const Command& c = step(h, t, s, rng() % 2 ? &p : nullptr);
    for (float v : {c.roll, c.pitch, c.gaz, c.yaw}) {
      ASSERT_TRUE(std::isfinite(v)) << i;
      ASSERT_LE(std::abs(v), 1.f) << i;
    }
    if (c.action == Command::Action::none && prev.action == Command::Action::none) {
      ASSERT_LE(std::abs(c.roll - prev.roll), 0.1f + 1e-6f) << i;
      ASSERT_LE(std::abs(c.yaw - prev.yaw), 0.1f + 1e-6f) << i;
    }
    prev = c;
  }
}

}  // namespace
}  // namespace skygraph::control
