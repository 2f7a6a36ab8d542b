#pragma once

#include <skygraph/skygraph.hpp>

#include <array>
#include <deque>
#include <optional>
#include <string>

namespace skygraph::control {

// One axis of the drone: a wanted speed becomes a stick through a model of the drone's speed
// curve that is measured while it flies, so the same parameters fly a drone whose curve nobody
// entered. The model is the study's shape (eq. 37): past the dead zone the drone moves at
// min_speed plus gain x (stick - dead zone); a tilt-proportional AR.Drone 2.0 is min_speed 0.
// Both are re-estimated from (stick, reported speed) pairs by recursive least squares with
// forgetting, the stick lagged as the drone lags it; they start from a prior (the study's
// curve, or a `skygraph calibrate` profile).
//
//   SpeedLoop x({2.0, 0.0, 0.5, 0.0});  double s = x.stick(0.8 /*m/s*/, state.vy_mps, dt, tuning);
class SpeedLoop {
 public:
  struct Prior {
    double gain = 3;        // m/s (deg/s for yaw) per unit of stick past the dead zone
    double dead_zone = 0;   // sticks below this do nothing
    double lag_s = 0.5;     // how late the speed follows the stick
    double min_speed = 0;   // the speed of the smallest stick past the dead zone
  };
  struct Tuning {
    double kp = 0, ki = 0;  // feedback on the speed error (per unit of gain, 1/s for ki)
    double adapt = 0.6;     // 1/s: how fast old pairs are forgotten (0: keep the prior)
    double range = 10;      // the gain stays within [prior / range, prior x range]
  };
  SpeedLoop() = default;
  explicit SpeedLoop(Prior p);
  // measured: NaN when unknown (no learning: the prior's open loop).
  double stick(double want, double measured, double dt, const Tuning& t);
  void relax() { integral_ = 0, last_ = 0; }  // a hover or an action: the loop starts again from rest
  void sent(double u) { last_ = u; }           // the stick that went out (after rate limits)
  // The drone's full stick now means f times what it did (a new control:euler_angle_max).
  void scale(double f);
  double gain() const { return theta_[1]; }
  double min_speed() const { return theta_[0]; }
  const Prior& prior() const { return prior_; }
  // How late the speed follows the stick, measured (s): of a bank of first-order lags of the
  // sticks sent, the one whose line through the origin explains the reported speeds best over
  // the last ~8 s (latency, attitude and drag lags together, as the position loop sees them).
  // The prior's lag until the sticks have moved enough to tell.
  double lag() const;

 private:
  static constexpr std::array<double, 14> kLags{0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0, 1.2, 1.5, 2.0};
  struct LagFit {
    double x = 0, sxx = 0, sxv = 0;  // the stick lagged by one kLags, and its forgetful sums
  };
  void fit_lag(double stick, double measured, double dt);
  std::array<LagFit, kLags.size()> lags_{};
  double svv_ = 0, scaled_ = 1;  // scaled_: what scale() has multiplied the speeds by
  Prior prior_;
  double theta_[2] = {0, 3};              // min_speed, gain
  double P_[2][2] = {{0, 0}, {0, 0}}, P0_[2] = {0, 0};  // their covariance, and its prior (a cap)
  double integral_ = 0, last_ = 0, lagged_ = 0;
};

// The target on the ground, in a frame that stays with the ground: the drone's odometry (navdata's
// speeds integrated along its heading) plus the target's offset from the drone. Its velocity is a
// line fitted to the last `window_s` of sightings (seen again further along his line after a gap
// longer than `max_gap_s`, one that spans the gap: a walker who outran the drone). Unlike the
// image's velocity it does not change when the drone speeds up, slows down or turns (the image's
// does, a lag later: fed forward, that lag rings a slow drone), and a lost target is predicted
// where he walks on the ground.
//
//   GroundTrack g;  g.move({vy, -vx}, yaw_rad, dt);  g.observe(t, offset_m, yaw_rad);
//   if (g.tracking(t)) { cv::Point2d v = g.velocity_body(yaw_rad); cv::Point2d e = g.offset_at(t, yaw_rad); }
class GroundTrack {
 public:
  double window_s = 0.6;  // seconds of sightings the velocity is fitted to
  double max_gap_s = 2;   // predict a lost target this long at most
  // Body vectors are (m right, m back) as the image shows them; the ground frame is the body
  // frame turned by the heading (yaw_rad, clockwise positive as navdata's psi).
  void move(cv::Point2d own_body, double yaw_rad, double dt);
  void observe(double t, cv::Point2d offset_body, double yaw_rad);
  bool tracking(double t) const { return !seen_.empty() && t - seen_.back().first <= max_gap_s; }
  bool known() const { return !seen_.empty(); }  // seen at least once since the last reset
  cv::Point2d velocity() const;  // ground frame, m/s (0 until the sightings span 0.2 s)
  cv::Point2d velocity_body(double yaw_rad) const { return to_body(velocity(), yaw_rad); }
  // Where the target is expected at t, from the drone (body frame, m).
  cv::Point2d offset_at(double t, double yaw_rad) const;
  void reset() { seen_.clear(), anchored_ = false; }

 private:
  static cv::Point2d to_body(cv::Point2d g, double yaw_rad);
  static cv::Point2d to_ground(cv::Point2d b, double yaw_rad);
  cv::Point2d odo_{0, 0};
  std::deque<std::pair<double, cv::Point2d>> seen_;  // (time, ground position)
  bool anchored_ = false;  // seen_ starts with the last sighting before a gap he walked across
};

// The study's flying-robot control (design step 9) as a state machine: one Mode at a time,
// every transition in next_mode(), one function per mode, Command::state = the mode's name.
//   landed   on the ground after a landing (or takeoff: false)
//   takeoff  not flying yet: take off (once)
//   acquire  no target yet: climb to `altitude` and look
//   rotate   target seen, |direction - forward| >= th_angle: yaw towards it (and keep centring)
//   center   target seen, |P - centre| >= th_pos: translate under it
//   hover    target seen and centred
//   chase    lost, N < th_n: fly towards where he is expected (his GroundTrack; else the prediction)
//   rise     lost, N >= th_n: climb rise_step (at most max_rises, below max_altitude) ...
//   search   ... and look search_frames at each height (both over his last expected place)
//   land     battery low, or the search is exhausted
// Speeds: a position error (m, from the image and the altitude) and the target's velocity give a
// wanted velocity; with speed_loop (default) each axis's SpeedLoop turns it into a stick closed on
// navdata's vx/vy, the altitude's and the heading's rates, with the gains measured in flight
// (starting from `profile`, a `skygraph calibrate` file, when given). speed_loop: false is the
// study's open loop: eq. 37's minimum speeds at the smallest stick, `top_speed` at full stick.
// The loops also measure how late the drone's speed follows its stick (SpeedLoop::lag()), and a
// position error is closed no faster than lag_response x that lag (a slower drone, a slower loop:
// else it rings), nor faster than `response`.
// A drone whose full stick is slower than the walker (a low control:euler_angle_max, a draggy
// hull) is asked for more tilt: after 1 s of full stick short of the wanted speed (where the
// speed is heading, not where it lags: speed + lag x acceleration) with the walker seen faster
// than 0.85 x the full-stick speed the loops measured, 1.5x the
// limit it shows (its reported tilt at full stick), up to max_tilt, the loops' gains scaled alike.
// Times come from the frames' timestamps. Sticks are clamped to [-1, 1], change by at most
// max_step per tick; NaN or infinite inputs give hover.
class FollowController : public Node {
 public:
  enum class Mode { landed, takeoff, acquire, rotate, center, hover, chase, rise, search, land };
  static const char* name(Mode m);

  // Optional: before the chain has found anyone there is no target yet (climb to `altitude`
  // and look: "acquire"); a tick without a new one reuses the last (a realtime queue can
  // be empty for a tick).
  static constexpr OptionalInput<Target> kTarget{"target", "the smoothed target (predict.kalman), N = missing"};
  static constexpr OptionalInput<Prediction> kPrediction{"prediction", "where the target is expected (chase, feed-forward)"};
  static constexpr OptionalInput<DroneState> kState{"state", "altitude, speeds, heading, flying, battery"};
  static constexpr OptionalInput<Frame> kFrame{"frame", "its size gives the image centre, its timestamp the time"};
  static constexpr Output<Command> kCommand{"command", "stick values in [-1, 1], an action, the state name"};
  static constexpr Param<double> kThPos{"th_pos", 40, "Th_p: centre distance (px) that starts a translation", range(0, 1000)};
  static constexpr Param<double> kThAngle{"th_angle", 25, "Th_theta: direction error (deg) that starts a rotation", range(0, 180)};
  static constexpr Param<int> kThN{"th_n", 30, "Th_N: lost frames before the search rises", range(1, 100000)};
  static constexpr Param<bool> kSpeedLoop{"speed_loop", true, "close each axis on the drone's reported speed and measure its gain (false: the study's open-loop curve)"};
  static constexpr Param<std::string> kProfile{"profile", "", "a speed profile from `skygraph calibrate` (YAML): the loop's starting gains", existing_path()};
  static constexpr Param<double> kSpeedGain{"speed_gain", 3.0, "speed loop: m/s per unit of stick it starts from without a profile, from no minimum speed (an AR.Drone 2.0 at its firmware's 12 deg: 2-3 m/s; the study's AR.Drone 18 km/h = 5 kept a 2 m/s drone's sticks too small while it learned; 0: the study's curve from the eq. 37 params and top_speed, measured worse on the other drones); it measures the real one", range(0, 25)};
  static constexpr Param<double> kBrake{"brake", 0.8, "speed loop: a position error is closed no faster than it can be stopped at this deceleration (m/s^2)", range(0.1, 20)};
  static constexpr Param<double> kMaxSpeed{"max_speed", 3.0, "speed loop: fastest wanted horizontal speed (m/s)", range(0.1, 20)};
  static constexpr Param<double> kAdapt{"adapt", 0.6, "speed loop: how fast old speed measurements are forgotten (1/s; 0: keep the prior)", range(0, 10)};
  static constexpr Param<double> kKpSpeed{"kp_speed", 0.0, "speed loop: proportional feedback on the speed error (1 rang with the camera tilt on every profile but the study's; the loop closes through the measured gain)", range(0, 5)};
  static constexpr Param<double> kKiSpeed{"ki_speed", 0.0, "speed loop: integral feedback on the speed error (1/s; 0.3 measured worse)", range(0, 10)};
  static constexpr Param<double> kClimbRate{"climb_rate", 0.7, "fastest wanted climb or descent (m/s)", range(0.05, 5)};
  static constexpr Param<double> kLateral{"lateral_cmps", 73.5, "open loop, eq. 37: minimum lateral speed (cm/s)", range(1, 500)};
  static constexpr Param<double> kForward{"forward_cmps", 82.06, "open loop, eq. 37: minimum forward speed (cm/s)", range(1, 500)};
  static constexpr Param<double> kVertical{"vertical_cmps", 10.17, "open loop, eq. 37: minimum vertical speed (cm/s)", range(1, 500)};
  static constexpr Param<double> kYaw{"yaw_dps", 9.10, "open loop, eq. 37: minimum yaw rate (deg/s)", range(0.1, 360)};
  static constexpr Param<double> kTopSpeed{"top_speed", 5.0, "open loop: speed at full stick (m/s; 18 km/h)", range(0.1, 20)};
  static constexpr Param<double> kTopVz{"top_vz", 1.0, "climb rate at full stick (m/s; the speed loop's prior)", range(0.05, 5)};
  static constexpr Param<double> kTopYaw{"top_yaw", 100, "yaw rate at full stick (deg/s; the speed loop's prior)", range(1, 720)};
  static constexpr Param<double> kTiltLimit{"tilt_limit", 12, "the drone's control:euler_angle_max when the run starts (deg; the AR.Drone firmware's default 0.2094 rad; a higher reported tilt at full stick overrides it)", range(5, 30)};
  // 0 -> 25, sync sim_follow (11 courses x 5 profiles x seeds 1-3): 157 -> 160 of 165
  // (ardrone2_indoor 30 -> 33: its 2.2 m/s fast walker; no profile fewer). Realtime, 10 runs per
  // profile: raised only on sluggish (7 runs), whose 1.1 m/s walker reads over 0.85 x its full
  // stick; in view there fell (sum over the runs 7.53 -> 6.56), 0 of 10 kept either way.
  static constexpr Param<double> kMaxTilt{"max_tilt", 25, "when full stick cannot keep up with a walker faster than it, raise control:euler_angle_max step by step up to this (deg; the AR.Drone firmware takes 5-30; 0: never change the drone's setting)", range(0, 30)};
  static constexpr Param<double> kDeadZone{"dead_zone", 0.02, "sticks below this do nothing", range(0, 0.5)};
  static constexpr Param<double> kResponse{"response", 0.5, "close a position error in about this long (s)", range(0.05, 20)};
  // sync sim_follow, 11 courses x 5 profiles x 3 seeds: 140 of 165 episodes at 0, 145 at 0.8
  // (sluggish 17 -> 21, no profile fewer), 142 at 1.0 (ardrone2_outdoor's gusts 31 -> 27).
  static constexpr Param<double> kLagResponse{"lag_response", 0.8, "speed loop: close a position error no faster than this many times the drone's measured speed lag (its loops' lag(); a faster position loop on a lagging drone rings: 0 = response alone)", range(0, 10)};
  // Follow-me modes are known to yaw about when the drone is almost over the person (MAVLINK.md §3):
  // there, a walking direction barely above its noise turns the drone for nothing.
  // Off by default: on the AR.Drone profiles' courses it cost 4 of 145 sync episodes (3 seeds) for
  // 11 % less turning; graphs/mavlink_tracking.yaml sets 0.5 (multicopter: 108 vs 109 of 110).
  static constexpr Param<double> kCalmRadius{"calm_radius", 0.0, "within this distance of the person (m), the yaw is limited by how fast they walk (0: never; mavlink_tracking.yaml: 0.5)", range(0, 10)};
  static constexpr Param<double> kCalmSpeed{"calm_speed", 0.2, "inside calm_radius, full yaw only for a person walking this fast (m/s); standing still: none", range(0.01, 5)};
  static constexpr Param<double> kYawResponse{"yaw_response", 4.0, "close a direction error in about this long (s; a faster turn swings the walker out of a slow drone's view: 1.5 lost more courses)", range(0.05, 20)};
  static constexpr Param<double> kFeedForward{"feed_forward", 0.5, "fraction of the target's ground velocity fed forward (1 feeds the drone's own speed back at full gain and runs away)", range(0, 2)};
  // A lost walker's track no longer moves with the drone (no new sightings): nothing feeds back,
  // and anything short of his whole speed falls further behind him. Sync sim_follow, 11 courses x
  // 5 profiles x 3 seeds: 148 of 165 episodes at 0.5 (feed_forward's share), 149 at 1; 150 with the
  // search keeping his pace too while his expected place still walks on (track_horizon).
  static constexpr Param<double> kChaseFeedForward{"chase_feed_forward", 1.0, "fraction of a lost target's ground velocity (his track) fed forward while chasing him", range(0, 2)};
  // Walking on is a guess: he may stop. Sync sim_follow (11 courses x 5 profiles x 3 seeds): 5 s with
  // max_tilt 25 followed ardrone2_indoor's 2.2 m/s fast walker (0 -> 3 of 3) and lost the walker who
  // sprints out of view and stops (course_leaves_view): 146 of 165 against 150 at 2 s.
  static constexpr Param<double> kTrackHorizon{"track_horizon", 2.0, "a lost target is expected to walk on along his ground track this long (s) after his last sighting", range(0, 60)};
  static constexpr Param<bool> kTilt{"tilt_compensation", true, "the bottom camera tilts with the drone: take the reported pitch and roll out of the target's offset (else flying tilts the target away and back: the loop rings)"};
  static constexpr Param<bool> kGroundTrack{"ground_track", true, "the target's velocity (feed-forward) and a lost target's place come from its track on the ground (odometry + offset), not from the image's Kalman velocity (which moves with the drone)"};
  static constexpr Param<bool> kAddOwnVelocity{"add_own_velocity", true, "feed-forward the target's ground velocity (image velocity + the drone's own)"};
  static constexpr Param<double> kAltitude{"altitude", 3.0, "working altitude (m), held while following", range(0.3, 20)};
  // A slow drone keeps a walker in view from higher up: the ground it sees grows with the height,
  // its lag and the tilt it needs do not. Measured, not assumed: the walker's ground speed against
  // the full-stick speed the loops measured (sync sim_follow, 3 seeds x 11 courses: see the README).
  static constexpr Param<double> kHeadroom{"speed_headroom", 0.5,
                                           "speed loop: while the walker takes more than this share of the drone's measured "
                                           "full-stick speed, follow from higher than `altitude`, in proportion (up to "
                                           "top_altitude; 0: always `altitude`)",
                                           range(0, 1)};
  static constexpr Param<double> kTopAltitude{"top_altitude", 6.0,
                                              "speed_headroom: the highest working altitude it may choose (m; the chain's "
                                              "scale is tested from 1.5 to 6 m)",
                                              range(0.3, 50)};
  static constexpr Param<double> kRiseStep{"rise_step", 0.5, "each search rise (m)", range(0.05, 10)};
  static constexpr Param<int> kMaxRises{"max_rises", 10, "the study allowed 10", range(0, 100)};
  static constexpr Param<double> kMaxAltitude{"max_altitude", 8.0, "never search above this (m)", range(0.5, 50)};
  static constexpr Param<int> kSearchFrames{"search_frames", 30, "frames to look at each search height", range(1, 100000)};
  static constexpr Param<double> kMaxStep{"max_step", 0.15, "largest stick change per 1/30 s of frame time (per tick at 30 Hz)", range(0.001, 2)};
  static constexpr Param<double> kMinBattery{"min_battery", 15, "land below this battery (%)", range(0, 100)};
  static constexpr Param<double> kFps{"fps", 0, "ticks per second when frames carry no usable timestamps (0: from the timestamps, else 30)", range(0, 1000)};
  static constexpr Param<double> kViewWidth{"view_width", kBottomCamera.width_per_m(), "ground width seen per metre of altitude (kBottomCamera: 2.91 m at 3 m)", range(0.05, 10)};
  static constexpr Param<int> kWidth{"width", 640, "image width when no frame is connected", range(16, 10000)};
  static constexpr Param<int> kHeight{"height", 480, "image height when no frame is connected", range(16, 10000)};
  static constexpr Param<bool> kTakeoff{"takeoff", true, "take off when the drone is on the ground at the start"};
  static NodeSpec spec() {
    return skygraph::spec("control.follow", Kind::controller, "The study's follow controller: centre, rotate, chase, rise, land",
                          kTarget, kPrediction, kState, kFrame, kCommand, kThPos, kThAngle, kThN, kSpeedLoop, kProfile,
                          kSpeedGain, kMaxSpeed, kBrake, kAdapt, kKpSpeed, kKiSpeed, kClimbRate, kLateral, kForward, kVertical, kYaw,
                          kTopSpeed, kTopVz, kTopYaw, kTiltLimit, kMaxTilt, kDeadZone, kResponse, kLagResponse, kYawResponse, kCalmRadius, kCalmSpeed, kFeedForward, kChaseFeedForward, kTrackHorizon, kTilt, kGroundTrack, kAddOwnVelocity,
                          kAltitude, kHeadroom, kTopAltitude, kRiseStep, kMaxRises, kMaxAltitude, kSearchFrames, kMaxStep, kMinBattery, kFps,
                          kViewWidth, kWidth, kHeight, kTakeoff);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;

  // Stick value for a wanted speed on an axis with the given speed curve (the open loop; tests).
  static double stick(double speed, double min_speed, double max_speed, double dead_zone);
  // The axes' loops (0 lateral, 1 forward, 2 vertical, 3 yaw): their measured gains, for tests and logs.
  const SpeedLoop& loop(int axis) const { return loops_[size_t(axis)]; }
  Mode mode() const { return mode_; }
  double response_s() const { return response_s_; }  // how long a position error takes to close now (s)

 private:
  // What one tick knows.
  struct Now {
    const Target* target = nullptr;
    const Prediction* prediction = nullptr;
    const DroneState* state = nullptr;
    cv::Size image;
    double altitude = 0, dt = 1.0 / 30, frame_s = 1.0 / 30;  // seconds since the last tick, per frame
    double t = 0;                                              // this tick's time (s)
    bool flying = true, seen = false;
  };
  Mode next_mode(const Now& n);  // every transition
  Command act(Mode m, const Now& n);
  Command takeoff(const Now&);
  Command acquire(const Now&);
  Command follow(const Now&);  // rotate, center, hover
  Command chase(const Now&);
  Command rise(const Now&);
  Command search(const Now&);
  Command land(const Now&);
  // Wanted velocities (m/s right, m/s back, m/s up, deg/s clockwise) -> sticks.
  void fly(Command& c, const Now& n, double right, double back, double up, double cw);
  // Returns the wanted horizontal velocity (m/s right, back).
  // brake: limit the approach (following); a chase after a lost target goes at full speed.
  // at: where the drone should be (m right, m back of it); ground: the target's velocity there.
  // feed_forward: the share of `ground` fed forward (NAN: the feed_forward param).
  cv::Point2d translate(Command& c, const Now& n, cv::Point2d at, cv::Point2d ground, double cw = 0, bool brake = true,
                        double feed_forward = NAN);
  cv::Point2d offset_m(const Now& n, cv::Point2f px) const;  // an image point, from the drone (tilt taken out)
  cv::Point2d image_velocity(const Now& n, cv::Point2f px, cv::Point2f vel_px) const;  // ground_track: false
  double yaw_rad(const Now& n) const;
  double climb_to(double want, const Now& n) const;
  cv::Point2d toward_last_place(const Now& n);  // rise, search: the wanted velocity (m/s right, back)
  cv::Point2d approach(cv::Point2d e) const;     // the velocity that closes a gap e (m) and stops at its end
  void measure(const DroneState* s, double t);
  // The altitude to follow from this tick: `altitude`, or higher for a walker fast for this drone.
  void update_working_altitude(const Now& n);
  double full_stick_speed() const;  // m/s, the slower horizontal axis, as the loops measured it
  // Full stick that falls short of the wanted speed for a while: ask for more tilt.
  void raise_tilt(const Command& c, const Now& n);

  Mode mode_ = Mode::acquire;
  Command last_;
  std::optional<Target> target_;
  bool took_off_ = false, landing_ = false;
  int rises_ = 0, waited_ = 0;
  double search_alt_ = 0;
  std::array<SpeedLoop, 4> loops_;
  cv::Point2d want_{0, 0}, got_{NAN, NAN};  // the last wanted and reported horizontal velocity (m/s right, back)
  double tilt_ = 12, short_s_ = 0;          // the tilt limit now (deg); how long full stick has fallen short
  double along_ = NAN, accel_ = 0;          // the reported speed along the wanted one, and its slope
  bool tilt_raised_ = false;
  double last_time_ = NAN, frame_interval_ = NAN;
  double response_s_ = 0.5;                 // how long a position error takes to close: response, or the measured lag's
  double walk_speed_ = 0, work_alt_ = NAN;  // the walker's recent top ground speed (m/s); the working altitude (m)
  // Rates measured from navdata: altitude and heading change between packets.
  struct Rate {  // a rate from readings that change slower than ticks
    double prev = NAN, since = NAN, value = NAN;
    void update(double now, double t, bool angle);
  };
  Rate vz_, yaw_rate_;
  GroundTrack ground_;
};

}  // namespace skygraph::control
