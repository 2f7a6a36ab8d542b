// control.follow against the simulator's drone profiles (plugins/sim/drone.hpp), without the
// vision chain: the speed loop measures each drone's gain and climbs as fast as the drone can.
// (Whole episodes per profile, with the chain: Chain.FollowsTheWalkerOnEveryDroneProfile.)
#include <gtest/gtest.h>

#include <skygraph/harness.hpp>

#include <algorithm>
#include <cmath>
#include <deque>

#include "../sim/drone.hpp"
#include "follow.hpp"

namespace skygraph::control {
namespace {

using F = FollowController;
constexpr double kDeg = CV_PI / 180;

struct Flight {
  double worst = 0;          // largest |offset| of the walker from the image centre, fraction of half the view
  double final_alt = 0;
  double climb_s = -1;       // time to reach 2.9 m from the start
  double gain = 0;           // the lateral loop's measured speed at a quarter stick, per unit of stick
  double worst_t = 0;
  double worst_late = 0;     // the same after 6 s (the start and the climb over)
  double final_gap = 0;      // ground distance from the drone to the walker at the end (m)
  double tilt_limit = 0;     // the drone's control:euler_angle_max at the end (deg)
  double lag = 0;            // the horizontal loops' measured lag at the end (s, the slower axis)
  double response = 0;       // how long the controller then takes to close a position error (s)
};

// What the drone's navdata reports (vx forward, vy right, heading clockwise from the start).
DroneState navdata(const sim::DroneModel& d) {
  const sim::DronePose& p = d.pose();
  const cv::Point2d v = d.measured_velocity();
  const double yaw = p.yaw_deg * kDeg;
  DroneState nav;
  nav.flying = p.flying, nav.altitude_m = p.z, nav.battery_pct = 90;
  nav.vx_mps = v.dot({std::cos(yaw), std::sin(yaw)}), nav.vy_mps = v.dot({std::sin(yaw), -std::cos(yaw)});
  nav.vz_mps = p.vz, nav.yaw_deg = -(p.yaw_deg - 90), nav.pitch_deg = p.pitch_deg, nav.roll_deg = p.roll_deg;
  return nav;
}

// Where the bottom camera (W x H, the study's scale) shows a ground point. The camera is fixed to
// the hull: nose down looks behind, right roll looks left (as sim::World::view).
cv::Point2f seen_at(const sim::DronePose& p, cv::Point2d ground, int W, int H) {
  const double yaw = p.yaw_deg * kDeg, hz = std::max(p.z, 0.3), m_per_px = 0.97 * hz / W;
  const cv::Point2d fwd(std::cos(yaw), std::sin(yaw)), right(std::sin(yaw), -std::cos(yaw));
  const cv::Point2d centre = p.xy + fwd * (hz * std::tan(p.pitch_deg * kDeg)) - right * (hz * std::tan(p.roll_deg * kDeg));
  const cv::Point2d rel = ground - centre;
  return {float(W / 2 + rel.dot(right) / m_per_px), float(H / 2 - rel.dot(fwd) / m_per_px)};
}

// A walker at 1.1 m/s: straight 8 s, a 90 degree turn, 6 s more. The drone starts low (0.5 m)
// and the walk starts at once: the climb and the follow overlap, as in issue 14's flights.
// jog: from 4 s on the walker speeds up to this over a second (m/s); turn: whether he turns at 8.5 s.
Flight fly(const sim::DroneProfile& prof, const std::string& params, double start_alt = 3.0, double jog = 1.1, bool turn = true) {
  Harness<F> h(params);
  sim::DroneModel d(sim::DronePose{{0, 0}, start_alt, 90, {}, 0, 0, 0, 0, true}, sim::Wind{}, 7, prof);
  sim::PictureClock pictures(prof, 7);
  const double dt = 1.0 / 120;  // physics
  const int W = 640, H = 480;
  cv::Point2d person(0, 0.3);
  double heading = 90, t = 0, next_nav = 0;
  DroneState nav;
  std::deque<std::pair<double, Command>> link;  // latency
  Flight out;
  cv::Point2f last_px(NAN, NAN);
  std::int64_t index = 0;
  while (t < 15) {
    t += dt;
    d.step(dt);
    if (t > 0.5) {
      if (turn && t > 8.5 && t < 9.5) heading = 90 + 90 * (t - 8.5);
      const double speed = 1.1 + (jog - 1.1) * std::clamp(t - 4.0, 0.0, 1.0);
      person += cv::Point2d(std::cos(heading * kDeg), std::sin(heading * kDeg)) * (speed * dt);
    }
    while (!link.empty() && link.front().first <= t) d.command(link.front().second), link.pop_front();
    const sim::DronePose& p = d.pose();
    if (t >= next_nav) nav = navdata(d), next_nav = t + 1 / prof.navdata_hz;  // navdata at its rate
    if (out.climb_s < 0 && p.z >= 2.9) out.climb_s = t;
    if (pictures.at(t) == sim::PictureClock::none) continue;
    const cv::Point2f px = seen_at(p, person, W, H);
    const bool in_view = px.x >= 0 && px.x < W && px.y >= 0 && px.y < H;
    const double off = std::max(std::abs(px.x - W / 2.0) / (W / 2.0), std::abs(px.y - H / 2.0) / (H / 2.0));
    if (t > 1.0 && off > out.worst) out.worst = off, out.worst_t = t;
    if (t > 6.0) out.worst_late = std::max(out.worst_late, off);
    Target tg;
    tg.present = in_view, tg.missing = in_view ? 0 : 1;
    tg.body = cv::RotatedRect(px, {90, 45}, 0);
    tg.direction_deg = std::fmod(heading - p.yaw_deg + 90 + 720, 360);
    Prediction pr;
    pr.position = px;
    pr.velocity = std::isfinite(last_px.x) ? px - last_px : cv::Point2f(0, 0);
    last_px = px;
    h.push(F::kTarget, tg).push(F::kPrediction, pr).push(F::kState, nav);
    h.push(F::kFrame, Frame{cv::Mat(H, W, CV_8UC1), index++, t});
    h.tick();
    link.emplace_back(t + prof.latency_s, *h.last(F::kCommand));
  }
  out.final_alt = d.pose().z;
  out.tilt_limit = d.profile().euler_angle_max_deg;
  out.final_gap = cv::norm(person - d.pose().xy);
  out.lag = std::max(h.node().loop(0).lag(), h.node().loop(1).lag());
  out.response = h.node().response_s();
  const SpeedLoop& l = h.node().loop(0);
  out.gain = (l.min_speed() + l.gain() * (0.25 - l.prior().dead_zone)) / 0.25;
  return out;
}

// The soak's flight without the vision: the walker goes round a closed loop at 1.2 m/s (8 s
// straight, a 90 degree turn over 6 s, four times a lap, a 5 s stop each lap). For minutes the
// sticks stay in a narrow band, and the speed model's least squares once lost its covariance's
// positive definiteness there: at 13.9 minutes the forward gain jumped to its cap (30 m/s per
// stick), the sticks became tiny and the walker walked out of the picture (as the 30-minute soak
// of the standard graph did at 13 minutes). The model must stay near the drone's curve.
TEST(FollowLong, FifteenMinutesOfASteadyWalkKeepTheSpeedModelNearTheDrone) {
  const sim::DroneProfile prof = sim::named_profile("study");
  Harness<F> h;
  sim::DroneModel d(sim::DronePose{{0, 0}, 3.0, 90, {}, 0, 0, 0, 0, true}, sim::Wind{}, 7, prof);
  const double dt = 1.0 / 120;  // physics; pictures at 30 Hz, navdata at the profile's rate
  const int W = 640, H = 480;
  cv::Point2d person(0, 0.3);
  double heading = 90, t = 0, next_nav = 0, next_pic = 0, worst_gain = 1;
  DroneState nav;
  std::int64_t index = 0, out_of_view = 0;
  const double truth = d.steady_speed(0, 0.25) / 0.25;  // horizontal, m/s per stick at a quarter stick
  while (t < 15 * 60) {
    t += dt;
    d.step(dt);
    const double lap = std::fmod(t, 61.0);
    if (lap < 56) {
      if (std::fmod(lap, 14.0) >= 8) heading += 15 * dt;
      person += cv::Point2d(std::cos(heading * kDeg), std::sin(heading * kDeg)) * (1.2 * dt);
    }
    const sim::DronePose& p = d.pose();
    if (t >= next_nav) nav = navdata(d), next_nav = t + 1 / prof.navdata_hz;
    if (t < next_pic) continue;
    next_pic = t + 1.0 / 30;
    const cv::Point2f px = seen_at(p, person, W, H);
    const bool in_view = px.x >= 0 && px.x < W && px.y >= 0 && px.y < H;
    out_of_view += !in_view;
    Target tg;
    tg.present = in_view, tg.missing = in_view ? 0 : 1;
    tg.body = cv::RotatedRect(px, {90, 45}, 0);
    tg.direction_deg = std::fmod(heading - p.yaw_deg + 90 + 720, 360);
    h.push(F::kTarget, tg).push(F::kState, nav).push(F::kFrame, Frame{cv::Mat(H, W, CV_8UC1), index++, t});
    h.tick();
    d.command(*h.last(F::kCommand));
    if (t > 60) {  // after the first minute's learning: the worst ratio of the model's to the drone's speed at a quarter stick
      const SpeedLoop& l = h.node().loop(1);
      const double r = (l.min_speed() + l.gain() * (0.25 - l.prior().dead_zone)) / 0.25 / truth;
      worst_gain = std::max(worst_gain, std::max(r, 1 / r));
    }
  }
  EXPECT_EQ(out_of_view, 0) << "pictures without the walker in 15 minutes";
  EXPECT_LT(worst_gain, 1.5) << "the forward model strayed from the drone's " << truth << " m/s per stick";
}

class EveryProfile : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryProfile, TheSpeedLoopMeasuresTheDronesGain) {
  const sim::DroneProfile prof = sim::named_profile(GetParam());
  // The drone's own limit throughout (raising it: FollowTilt), at `altitude` (speed_headroom: FollowHigher).
  const Flight f = fly(prof, "{ max_tilt: 0, speed_headroom: 0 }");
  EXPECT_NEAR(f.final_alt, 3.0, 0.3) << GetParam();
  // The curve it measured is the drone's where it flew (a quarter stick). The stick is lagged by
  // the loop's assumed 0.5 s: a drone that responds slower (ardrone2_outdoor, 0.8 s) reads about
  // a third low; the feedback through the wanted speed still flies it.
  sim::DroneModel d(sim::DronePose{}, sim::Wind{}, 1, prof);
  const double truth = d.steady_speed(0, 0.25) / 0.25;
  EXPECT_NEAR(f.gain / truth, 1.0, 0.35) << GetParam() << ": measured " << f.gain << " m/s per stick at 0.25, drone " << truth;
}

// The position loop is paced by the lag it measures (lag_response): the drone's attitude and drag
// lags and its link latency together, as a first-order lag seen through navdata.
TEST_P(EveryProfile, TheSpeedLoopMeasuresTheDronesLag) {
  const sim::DroneProfile prof = sim::named_profile(GetParam());
  const Flight f = fly(prof, "{ max_tilt: 0, speed_headroom: 0 }");
  const double truth = prof.tau + prof.tau_tilt + prof.latency_s;
  EXPECT_NEAR(f.lag / truth, 1.0, 0.35) << GetParam() << ": measured " << f.lag << " s, drone " << truth;
  // A lagging drone's position loop is paced by it (lag_response 0.8); a quick one keeps `response`.
  EXPECT_NEAR(f.response, std::max(0.5, 0.8 * f.lag), 1e-9) << GetParam();
  const Flight fixed = fly(prof, "{ max_tilt: 0, speed_headroom: 0, lag_response: 0 }");
  EXPECT_DOUBLE_EQ(fixed.response, 0.5) << GetParam();
}

TEST_P(EveryProfile, ClimbsToWorkingAltitudeAsFastAsTheDroneCan) {
  const sim::DroneProfile prof = sim::named_profile(GetParam());
  const Flight f = fly(prof, "", 0.5);
  const double fastest = 2.4 / std::min(prof.max_vz, 0.7);  // climb_rate 0.7 m/s, or the drone's limit
  ASSERT_GT(f.climb_s, 0) << GetParam() << " never reached 2.9 m";
  EXPECT_LT(f.climb_s, 1.6 * fastest + 1.5) << GetParam();
}

// A walker who starts jogging faster than the drone's full stick (the indoor hull at 12 deg:
// 2.04 m/s): full stick falls short, so the controller asks for more tilt and keeps up with him;
// left at the drone's own limit it falls further behind every second. (At 2.4 m/s the camera,
// tilted 14 deg, looks 0.75 m behind the drone: keeping pace is not yet keeping him in view.)
TEST(FollowTilt, ADroneTooSlowForTheWalkerIsAskedForMoreTilt) {
  const sim::DroneProfile prof = sim::named_profile("ardrone2_indoor");
  const Flight raised = fly(prof, "max_tilt: 25", 3.0, 2.4, false);
  EXPECT_GT(raised.tilt_limit, 12.5);
  EXPECT_LE(raised.tilt_limit, 25.0);
  EXPECT_LT(raised.final_gap, 1.5);
  const Flight kept = fly(prof, "max_tilt: 0", 3.0, 2.4, false);
  EXPECT_DOUBLE_EQ(kept.tilt_limit, 12.0);
  EXPECT_GT(kept.final_gap, 2.5);
}

// A walker at 1.1 m/s takes three quarters of the sluggish drone's full stick (1.44 m/s): it
// follows from higher up, where its lag is a smaller part of the view, and keeps him nearer the
// centre than at 3 m once the start is over (he sets off at once, before the drone can move or
// knows his speed). The study's drone (5 m/s at full stick) stays at `altitude`.
TEST(FollowHigher, ASlowDroneFollowsFromHigherUpAFastOneAtItsAltitude) {
  const Flight high = fly(sim::named_profile("sluggish"), "", 3.0);
  const Flight kept = fly(sim::named_profile("sluggish"), "speed_headroom: 0", 3.0);
  EXPECT_GT(high.final_alt, 3.8);
  EXPECT_LE(high.final_alt, 6.0 + 0.2);
  EXPECT_NEAR(kept.final_alt, 3.0, 0.3);
  EXPECT_LT(high.worst_late, kept.worst_late);
  EXPECT_LT(high.worst_late, 1.0) << "the walker left the view after the start (at 3 m he does)";
  EXPECT_DOUBLE_EQ(high.tilt_limit, 12.0) << "a walker slower than its full stick is no reason for more tilt (max_tilt 25)";
  EXPECT_GT(kept.worst_late, 1.0) << "the case no longer needs the height";
  const Flight study = fly(sim::named_profile("study"), "", 3.0);
  EXPECT_NEAR(study.final_alt, 3.0, 0.3);
}

INSTANTIATE_TEST_SUITE_P(Profiles, EveryProfile,
                         ::testing::Values("study", "ardrone2_indoor", "ardrone2_outdoor", "sluggish", "twitchy"));

}  // namespace
}  // namespace skygraph::control
