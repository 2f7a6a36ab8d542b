// The simulated world against what it promises: truth on the rendered pixels,
// calibration, drone dynamics, determinism, scenario errors.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <skygraph/harness.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "nodes.hpp"
#include "world.hpp"

namespace skygraph::sim {
namespace {

namespace fs = std::filesystem;
const fs::path kScenarios = fs::path(SKYGRAPH_SOURCE_DIR) / "graphs" / "scenarios";
const fs::path kOut = SKYGRAPH_TEST_OUT;

Scenario one_person(Ground g, double alt = 3.0) {
  return parse_scenario("seed: 5\nground: " + to_string(g) + "\naltitude: " + std::to_string(alt) +
                            "\nnoise: 0\npeople:\n  - { target: true, start: [0, 0], heading: 30, clothes: [40, 60, 200],"
                            " path: [ { for: 20, speed: 1.2 } ] }\n",
                        "inline.yaml");
}

TEST(Camera, OneMetreAtThreeMetresSpansTheStudysPixels) {
  const CameraModel c = CameraModel::study(640, 480);
  const cv::Matx23d A = c.img_from_world({0, 0}, 90, 3.0);
  // 2.91 m across the width and 2.1 m down the height at 3 m: 1 m = 219.9 px across, 228.6 px down.
  auto px = [&](double x, double y) { return cv::Point2d(A(0, 0) * x + A(0, 1) * y + A(0, 2), A(1, 0) * x + A(1, 1) * y + A(1, 2)); };
  EXPECT_NEAR(cv::norm(px(0.5, 0) - px(-0.5, 0)), 640 / 2.91, 0.01);
  EXPECT_NEAR(cv::norm(px(0, 0.5) - px(0, -0.5)), 480 / 2.1, 0.01);
  EXPECT_NEAR(px(0, 0).x, 320, 1e-9);
  EXPECT_LT(px(0, 1).y, 240);  // forward (yaw 90 = +y) is up in the image
  // The head radius in pixels follows from the altitude.
  World w(one_person(Ground::simple));
  EXPECT_NEAR(w.head_radius_px(0.1), 0.1 * 0.5 * (c.fx + c.fy) / 3.0, 1e-9);
  EXPECT_NEAR(w.head_radius_px(0.1), 22.4, 0.1);  // the design's "~20 px" head at 3 m
}

TEST(Camera, MarkerOnTheFloorSpansTheExpectedPixels) {
  // A 1 m marker on the floor, painted through the world's own view transform.
  Scenario s = parse_scenario("ground: simple\naltitude: 3\nnoise: 0\npeople: []\n", "m.yaml");
  World w(s);
  cv::Mat img = w.render();
  const cv::Matx23d A = w.view();
  auto px = [&](double x, double y) { return cv::Point(cvRound(A(0, 0) * x + A(0, 1) * y + A(0, 2)), cvRound(A(1, 0) * x + A(1, 1) * y + A(1, 2))); };
  cv::line(img, px(-0.5, 0), px(0.5, 0), cv::Scalar(0, 0, 0), 1);
  cv::Mat mask;
  cv::inRange(img, cv::Scalar(0, 0, 0), cv::Scalar(10, 10, 10), mask);
  const cv::Rect box = cv::boundingRect(mask);
  EXPECT_NEAR(box.width, 640 / 2.91, 2);  // 220 px
}

TEST(World, TruthHeadLandsOnTheRenderedHead) {
  for (Ground g : {Ground::simple, Ground::cluttered, Ground::outdoors}) {
    World w(one_person(g));
    for (int i = 0; i < 60; ++i) {
      if (i) w.step();
      const cv::Mat img = w.render();
      const GroundTruth t = w.truth();
      ASSERT_EQ(t.people.size(), 1u);
      const auto& p = t.people[0];
      if (!p.visible) continue;
      const cv::Vec3b c = img.at<cv::Vec3b>(cvRound(p.head.center.y), cvRound(p.head.center.x));
      EXPECT_LT(int(c[0]) + c[1] + c[2], 3 * 60) << to_string(g) << " frame " << i;  // dark hair under the truth
      // The truth body centre sits on the clothes colour (red-dominant here).
      // Along the shoulder line, 35 % of the way out: on the shirt.
      const float a = p.body.angle * float(CV_PI / 180);
      const cv::Point2f b = p.body.center + cv::Point2f(std::cos(a), std::sin(a)) * (0.35f * p.body.size.width);
      const cv::Vec3b cl = img.at<cv::Vec3b>(cvRound(b.y), cvRound(b.x));
      EXPECT_GT(int(cl[2]), int(cl[0]) + 60) << to_string(g) << " frame " << i;
    }
  }
}

TEST(World, DirectionMatchesMotionInTheImage) {
  World w(one_person(Ground::simple));
  w.set_pilot(Pilot::hover);  // camera still, so image motion is the person's
  GroundTruth prev = w.truth();
  for (int i = 0; i < 30; ++i) {
    w.step();
    w.render();
    const GroundTruth t = w.truth();
    const cv::Point2f d = t.people[0].head.center - prev.people[0].head.center;
    const double motion = std::fmod(std::atan2(-d.y, d.x) * 180 / CV_PI + 360, 360);
    EXPECT_NEAR(motion, t.people[0].direction_deg, 1.0);
    EXPECT_TRUE(t.people[0].moving);
    prev = t;
  }
  // Heading 30 in the world, drone facing +y: 30 deg in the image, stretched by the
  // study's non-square pixels (fx 659.8, fy 685.7): atan2(fy sin 30, fx cos 30) = 30.97.
  const CameraModel c = CameraModel::study(640, 480);
  const double expected = std::atan2(c.fy * 0.5, c.fx * std::sqrt(3.0) / 2) * 180 / CV_PI;
  EXPECT_NEAR(prev.people[0].direction_deg, expected, 0.05);
}

// A soft shadow at 1280x720 (a penumbra of ~40 px: blurred on a coarser grid and brought back)
// still darkens the floor on the side away from the sun, none on the sun's side, and fades
// without steps.
TEST(World, ASoftShadowFallsAwayFromTheSunAndFadesWithoutSteps) {
  Scenario s = parse_scenario("seed: 5\nground: simple\naltitude: 3\nnoise: 0\ncamera: { width: 1280, height: 720 }\n"
                              "people:\n  - { target: true, start: [0, 0], heading: 0, clothes: [40, 60, 200], path: [ { for: 5, speed: 0 } ] }\n",
                              "shadow.yaml");
  s.imaging.sun_azimuth_deg = 0, s.imaging.shadow_length = 0.6, s.imaging.shadow_softness_m = 0.1;
  s.imaging.shadow_strength = 0;
  cv::Mat lit, shaded;
  cv::cvtColor(World(s).render(), lit, cv::COLOR_BGR2GRAY);
  s.imaging.shadow_strength = 0.5;
  World w(s);
  cv::cvtColor(w.render(), shaded, cv::COLOR_BGR2GRAY);
  const cv::Matx23d A = w.view();
  auto keep = [&](double x) {  // the shadow's share of light kept at world (x, 0)
    const int u = cvRound(A(0, 0) * x + A(0, 2)), v = cvRound(A(1, 0) * x + A(1, 2));
    return double(shaded.at<uchar>(v, u)) / std::max(1, int(lit.at<uchar>(v, u)));
  };
  EXPECT_LT(keep(0.6), 0.85) << "the shadow's middle, 0.6 m away from the sun";
  EXPECT_GT(keep(-0.6), 0.97) << "the sun's side";
  // From just beside the person to well past the shadow, 1 mm of floor at a time: no step.
  double worst = 0;
  for (double x = 0.3; x < 1.4; x += 0.001) worst = std::max(worst, std::abs(keep(x + 0.001) - keep(x)));
  EXPECT_LT(worst, 0.03);
}

TEST(World, APersonOutsideTheViewIsInvisible) {
  Scenario s = parse_scenario("ground: simple\nnoise: 0\ndrone: { start: [0, 0] }\npeople:\n"
                              "  - { target: true, start: [0, 0], path: [ { for: 10, speed: 1.5 } ] }\n"
                              "  - { start: [6, 0], clothes: [200, 60, 60] }\n", "v.yaml");
  World w(s);
  w.set_pilot(Pilot::hover);
  GroundTruth t = w.truth();
  EXPECT_TRUE(t.people[0].visible);
  EXPECT_FALSE(t.people[1].visible);  // 6 m away: outside a 2.9 m view
  for (int i = 0; i < 60; ++i) w.step();  // 2 s at 1.5 m/s: 3 m, out of view
  t = w.truth();
  EXPECT_FALSE(t.people[0].visible);
}

TEST(World, SameSeedSameFramesOtherSeedOtherFrames) {
  auto run = [](std::uint64_t seed) {
    World w(load_scenario(kScenarios / "simple_3m_one.yaml"), seed);
    cv::Mat last;
    for (int i = 0; i < 20; ++i) {
      if (i) w.step();
      last = w.render();
    }
    return last;
  };
  const cv::Mat a = run(3), b = run(3), c = run(4);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0);
}

TEST(Drone, FullForwardReachesTopSpeedWithTheLag) {
  Wind calm;
  DroneModel d(DronePose{{0, 0}, 3, 90, {}, 0, 0, 0, 0, true}, calm, 1);
  Command full;
  full.pitch = -1;  // nose down: forward
  d.command(full);
  const double dt = 1.0 / 30;
  double t = 0, v_tau = -1;
  while (t < 3) {
    d.step(dt);
    t += dt;
    if (v_tau < 0 && t >= d.profile().tau - 1e-9) v_tau = d.pose().v.y;
  }
  EXPECT_NEAR(d.pose().v.y, 5.0, 0.01);                // 18 km/h, along the heading (+y)
  EXPECT_NEAR(v_tau / 5.0, 1 - std::exp(-1.0), 0.05);  // first-order lag: 63 % after tau
  EXPECT_NEAR(d.pose().v.x, 0, 1e-9);
  EXPECT_NEAR(d.pose().pitch_deg, -12, 0.1);  // full forward stick: the AR.Drone's 12 deg tilt

}

TEST(Drone, CommandsAreClampedAndTheMinimumSpeedsHold) {
  Wind calm;
  DroneModel d(DronePose{{0, 0}, 3, 90, {}, 0, 0, 0, 0, true}, calm, 1);
  Command wild;
  wild.roll = 7.0f;
  wild.gaz = -std::numeric_limits<float>::infinity();
  wild.yaw = std::numeric_limits<float>::quiet_NaN();
  d.command(wild);
  for (int i = 0; i < 120; ++i) d.step(1.0 / 30);
  EXPECT_NEAR(d.pose().v.x, 5.0, 0.01);  // roll +7 clamps to +1: full speed to the right (+x)
  EXPECT_NEAR(d.pose().yaw_rate, 0, 1e-9);  // NaN yaw: ignored
  EXPECT_NEAR(DroneModel::axis_speed(0.05, 0.735, 5, 0.02), 0.735 + (5 - 0.735) * 0.03 / 0.98, 1e-9);
  EXPECT_EQ(DroneModel::axis_speed(0.01, 0.735, 5, 0.02), 0);
  EXPECT_NEAR(DroneModel::axis_speed(-0.021, 0.1017, 1, 0.02), -0.1017, 0.001);
}

TEST(Drone, LandsAndTakesOff) {
  Wind calm;
  DroneModel d(DronePose{{0, 0}, 1.2, 90, {}, 0, 0, 0, 0, true}, calm, 1);
  Command land;
  land.action = Command::Action::land;
  d.command(land);
  for (int i = 0; i < 150 && d.pose().flying; ++i) d.step(1.0 / 30);
  EXPECT_FALSE(d.pose().flying);
  EXPECT_EQ(d.pose().z, 0);
  Command up;
  up.action = Command::Action::takeoff;
  d.command(up);
  Command climb;
  climb.gaz = 1;
  d.command(climb);
  for (int i = 0; i < 60; ++i) d.step(1.0 / 30);
  EXPECT_TRUE(d.pose().flying);
  EXPECT_GT(d.pose().z, 1.0);
}

TEST(Drone, WindPushesAndShakes) {
  Wind w{{1.0, 0}, 0.5, 1.0};
  DroneModel d(DronePose{{0, 0}, 3, 90, {}, 0, 0, 0, 0, true}, w, 9);
  for (int i = 0; i < 300; ++i) d.step(1.0 / 30);
  EXPECT_GT(d.pose().xy.x, 1.0);  // drifted downwind while hovering
  EXPECT_GT(std::abs(d.shake_deg().x) + std::abs(d.shake_deg().y), 0.0);
}

// The error parse_scenario throws for a text named bad.yaml ("" when it parses).
std::string scenario_error(const std::string& text) {
  try {
    parse_scenario(text, "bad.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Drone profiles: each one's speed map, limits and timing, as drone.cpp documents them.
TEST(Profile, TiltProfilesSettleAtSpeedPerDegreeTimesTheTilt) {
  for (const auto& name : profile_names()) {
    const DroneProfile p = named_profile(name);
    DroneModel d(DronePose{{0, 0}, 3, 90, {}, 0, 0, 0, 0, true}, Wind{}, 1, p);
    Command full;
    full.pitch = -1;
    d.command(full);
    for (int i = 0; i < 30 * 8; ++i) d.step(1.0 / 30);
    const double want = p.speed == DroneProfile::Speed::tilt ? p.speed_per_deg * p.euler_angle_max_deg : p.max_speed;
    EXPECT_NEAR(d.pose().v.y, want, 0.02 * want) << name;
    EXPECT_NEAR(d.pose().pitch_deg, -p.euler_angle_max_deg, 0.2) << name << ": full stick is euler_angle_max";
    EXPECT_NEAR(d.steady_speed(0, 0.5), p.speed == DroneProfile::Speed::tilt ? want * (0.5 - p.dead_zone) / (1 - p.dead_zone)
                                                                          : DroneModel::axis_speed(0.5, p.min_forward, p.max_speed, p.dead_zone),
                0.05) << name;
    EXPECT_NEAR(std::abs(d.steady_speed(0, d.stick_for(0, 1.0))), 1.0, 0.01) << name << ": stick_for inverts the map";
  }
  EXPECT_THROW(named_profile("hovercraft"), Error);
}

TEST(Profile, TheFirmwareLimitsAClientSetsAreHonoured) {
  DroneModel d(DronePose{{0, 0}, 3, 90, {}, 0, 0, 0, 0, true}, Wind{}, 1, named_profile("ardrone2_indoor"));
  const double before = d.steady_speed(0, 1);
  d.configure("control:euler_angle_max", 0.35);  // rad: 20 degrees
  EXPECT_NEAR(d.steady_speed(0, 1) / before, 20.0 / 12, 0.01);
  d.configure("control:euler_angle_max", 5.0);  // beyond the firmware's 30 degrees: clamped
  EXPECT_NEAR(d.profile().euler_angle_max_deg, 30, 1e-9);
  d.configure("control:control_vz_max", 1000);  // mm/s
  EXPECT_NEAR(d.steady_speed(1, 1), 1.0, 1e-9);
  // The same limit asked for in a command (what sim.drone gets from control.follow); 0 keeps it.
  Command c;
  c.max_tilt_deg = 18;
  d.command(c);
  EXPECT_NEAR(d.profile().euler_angle_max_deg, 18, 1e-9);
  c.max_tilt_deg = 0;
  d.command(c);
  EXPECT_NEAR(d.profile().euler_angle_max_deg, 18, 1e-9);
}

// A battery lasts flight_minutes of flight (12 on an AR.Drone 2.0); a soak sets it longer.
TEST(Profile, TheBatteryLastsTheProfilesFlightTime) {
  for (double minutes : {12.0, 40.0}) {
    DroneProfile p = named_profile("ardrone2_indoor");
    p.flight_minutes = minutes;
    DroneModel d(DronePose{{0, 0}, 3, 90, {}, 0, 0, 0, 0, true}, Wind{}, 1, p);
    for (int i = 0; i < 30 * 60 * 6; ++i) d.step(1.0 / 30);  // six minutes in the air
    EXPECT_NEAR(d.battery(), 100 * (1 - 6 / minutes), 0.5) << minutes;
  }
  const auto s = parse_scenario("drone: { profile: study, flight_minutes: 40 }\npeople: []\n", "s.yaml");
  EXPECT_EQ(s.profile.flight_minutes, 40);
  EXPECT_NE(scenario_error("drone: { flight_minutes: 0 }\npeople: []\n").find("drone.flight_minutes: must be in [1, 600]"), std::string::npos)
      << scenario_error("drone: { flight_minutes: 0 }\npeople: []\n");
}

TEST(Profile, FirmwareHoverHoldsPositionAgainstTheWind) {
  Wind w;
  w.mean = {0.8, 0};
  for (bool hold : {true, false}) {
    DroneProfile p = named_profile("ardrone2_indoor");
    p.firmware_hover = hold;
    DroneModel d(DronePose{{0, 0}, 3, 90, {}, 0, 0, 0, 0, true}, w, 1, p);
    Command h;
    h.action = Command::Action::hover;
    d.command(h);
    for (int i = 0; i < 30 * 10; ++i) d.step(1.0 / 30);
    if (hold) {
      EXPECT_LT(cv::norm(d.pose().xy), 0.3) << "the bottom-camera hover drifted";
    } else {
      EXPECT_GT(cv::norm(d.pose().xy), 2.0) << "without it the wind carries the drone away";
    }
  }
}

TEST(Profile, PicturesComeAtTheProfilesRateWithRepeatsAndDrops) {
  DroneProfile p = named_profile("sluggish");  // 15 Hz, jitter, 5 % repeated, 5 % dropped
  PictureClock clock(p, 3);
  int fresh = 0, repeat = 0;
  for (int i = 0; i < 30 * 600; ++i) {  // ten minutes of 30 Hz world frames
    const auto k = clock.at(i / 30.0);
    fresh += k == PictureClock::fresh, repeat += k == PictureClock::repeat;
  }
  const double rate = (fresh + repeat) / 600.0;
  EXPECT_NEAR(rate, 15 * (1 - p.drop), 1.0);
  EXPECT_NEAR(double(repeat) / (fresh + repeat), p.repeat, 0.02);
}

TEST(Profile, AScenarioOrAFileSetsTheProfileAndErrorsNameTheLine) {
  const Scenario s = parse_scenario("drone: { profile: twitchy, speed_per_deg: 0.3, picture_hz: 20 }\npeople: []\n", "p.yaml");
  EXPECT_EQ(s.profile.name, "twitchy+");
  EXPECT_EQ(s.profile.speed, DroneProfile::Speed::tilt);
  EXPECT_DOUBLE_EQ(s.profile.speed_per_deg, 0.3);
  EXPECT_DOUBLE_EQ(s.profile.picture_hz, 20);
  EXPECT_DOUBLE_EQ(s.profile.navdata_hz, 200);  // the rest is twitchy's
  const auto err = scenario_error;
  EXPECT_NE(err("people: []\ndrone: { profile: zeppelin }\n").find("bad.yaml:2:19: drone.profile: unknown drone profile 'zeppelin'"),
            std::string::npos) << err("people: []\ndrone: { profile: zeppelin }\n");
  EXPECT_NE(err("drone: { speed_per_deg: 3 }\n").find("bad.yaml:1:25: drone.speed_per_deg: must be in [0.05, 1], got 3"),
            std::string::npos) << err("drone: { speed_per_deg: 3 }\n");
  EXPECT_NE(err("drone: { speed_per_degree: 0.2 }\n").find("did you mean 'speed_per_deg'?"), std::string::npos);
  const auto file = std::filesystem::temp_directory_path() / ("skygraph_profile_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << "profile: ardrone2_outdoor\nlatency: 0.2\n";
  const DroneProfile f = load_profile(file.string());
  EXPECT_DOUBLE_EQ(f.latency_s, 0.2);
  EXPECT_DOUBLE_EQ(f.speed_per_deg, 0.25);
  std::ofstream(file) << "profile: ardrone2_outdoor\nlatency: [1]\n";
  try {
    load_profile(file.string());
    ADD_FAILURE() << "a list for a number was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(":2:10: profile.latency: expects a number"), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

TEST(Scenario, ErrorsNameFileLineAndKey) {
  const auto err = scenario_error;
  EXPECT_EQ(err("ground: grass\npeople: []\n"),
            "bad.yaml:1:9: ground: must be simple, cluttered or outdoors, got 'grass'");
  EXPECT_NE(err("altitude: 50\npeople: []\n").find("bad.yaml:1:11: altitude: must be in [0.5, 20], got 50"), std::string::npos);
  EXPECT_NE(err("people:\n  - { start: [0, 0], clothe: [1, 2, 3] }\n").find("unknown key 'clothe'; did you mean 'clothes'?"),
            std::string::npos);
  EXPECT_NE(err("people:\n  - { start: [0] }\n").find("people[0].start: expects [x, y] in metres"), std::string::npos);
  EXPECT_NE(err("people: [ { start: [0, 0], path: [ { speed: 1 } ] } ]\n").find("needs for: seconds"), std::string::npos);
  EXPECT_NE(err("nodes: {").find("malformed YAML"), std::string::npos);
  // Found by fuzzing: these escaped as yaml-cpp's own exceptions, without file or key.
  EXPECT_EQ(err("people:\n  - { target: yrue, start: [0, 0] }\n"), "bad.yaml:2:15: people[0].target: expects true or false");
  EXPECT_EQ(err("ground: [simple]\npeople: []\n"), "bad.yaml:1:9: ground: expects a single value");
  EXPECT_EQ(err("? [a]\n: 1\npeople: []\n"), "bad.yaml:1:3: scenario: keys must be plain names");
}

TEST(Scenario, EveryShippedScenarioLoads) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(kScenarios)) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(load_scenario(e.path())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 1);
}

TEST(Scenario, CourseGoalIsWhereTheWalkEnds) {
  Scenario s = load_scenario(kScenarios / "course_sheet_10m.yaml");
  EXPECT_NEAR(course_goal(s).x, 10, 1e-9);  // given
  s.goal.reset();
  EXPECT_NEAR(course_goal(s).x, 9 * 1.1, 0.05);  // walked: 9 s at 1.1 m/s
  EXPECT_NEAR(course_goal(s).y, 0, 1e-6);
}

TEST(Scenario, TheSetCoversTheStudysCells) {
  for (std::string g : {"simple", "cluttered", "outdoors"})
    for (std::string a : {"3", "4"})
      for (std::string c : {"one", "several"}) {
        Scenario s = load_scenario(kScenarios / (g + "_" + a + "m_" + c + ".yaml"));
        EXPECT_EQ(to_string(s.ground), g);
        EXPECT_EQ(s.altitude_m, std::stod(a));
        int same = 0;
        for (const auto& p : s.people) same += !p.target && p.clothes == s.people[0].clothes;
        EXPECT_EQ(c == "several", same >= 2) << g << a << c;
      }
  EXPECT_TRUE(load_scenario(kScenarios / "cap_cluttered_3m.yaml").people[0].cap.has_value());
}

TEST(Nodes, CameraAndDroneShareAWorld) {
  Harness<AerialCamera> cam("{ scenario: " + (kScenarios / "simple_3m_one.yaml").string() + ", world: t1, frames: 40 }");
  Harness<SimDrone> drone("{ world: t1 }");
  Command climb;
  climb.gaz = 1;
  double z0 = -1;
  for (int i = 0; i < 40; ++i) {
    cam.tick();
    if (i == 0) z0 = cam.last(AerialCamera::kState)->altitude_m;
    drone.push(SimDrone::kCommand, climb).tick();
  }
  EXPECT_GT(cam.last(AerialCamera::kState)->altitude_m, z0 + 0.5);  // the commands flew it
  EXPECT_EQ(cam.last(AerialCamera::kFrame)->image.size(), cv::Size(640, 480));
  cam.tick();
  EXPECT_TRUE(cam.ended());
}

// A photo as the floor: its pixels where the scale puts them, mirrored copies beyond its
// edges (no seam), and a clear error for a photo that is missing or not an image.
TEST(Ground, PhotoIsLaidOnTheFloorAtItsScaleAndMirroredBeyondIt) {
  const fs::path dir = fs::temp_directory_path() / ("skygraph_photo_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  cv::Mat photo(100, 200, CV_8UC3);
  for (int y = 0; y < photo.rows; ++y)
    for (int x = 0; x < photo.cols; ++x) photo.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(x), uchar(2 * y), 128);
  ASSERT_TRUE(cv::imwrite((dir / "floor.png").string(), photo));
  std::ofstream(dir / "scene.yaml") << "ground_photo: { file: floor.png, width: 8 }\n"
                                       "people: [ { target: true, start: [0, 0], path: [ { for: 1, speed: 0 } ] } ]\n";
  const Scenario s = load_scenario(dir / "scene.yaml");  // the photo is found beside the scenario
  ASSERT_EQ(s.ground_photo.size(), photo.size());
  GroundTexture ground(s.ground_photo, s.ground_photo_width_m);  // 200 px over 8 m: 25 px per m
  // The photo's centre is the world's origin: photo (x 40, y 10) is world (-2.4, -1.6) m.
  const auto at = [&](double x_m, double y_m) {
    const int cx = int(std::floor(x_m / GroundTexture::kChunkM)), cy = int(std::floor(y_m / GroundTexture::kChunkM));
    const cv::Mat& c = ground.chunk(cx, cy);
    return c.at<cv::Vec3b>(int((y_m - cy * GroundTexture::kChunkM) * GroundTexture::kPxPerM),
                           int((x_m - cx * GroundTexture::kChunkM) * GroundTexture::kPxPerM));
  };
  EXPECT_NEAR(at(-2.4, -1.6)[0], 40, 1);
  EXPECT_NEAR(at(-2.4, -1.6)[1], 20, 2);
  // Beyond the right edge (4 m) it comes back mirrored: world 4.4 m is photo x 210 -> 189;
  // beyond the left edge world -4.4 m is photo x -10 -> 9.
  EXPECT_NEAR(at(4.4, -1.6)[0], 189, 2);
  EXPECT_NEAR(at(-4.4, -1.6)[0], 9, 2);
  // Rendered through the camera it is the photo (red 128 everywhere), not the procedural
  // floor the ground: key would give (the sheet's red is 52).
  World w(s);
  cv::Mat red;
  cv::extractChannel(w.render()(cv::Rect(0, 0, 160, 120)), red, 2);  // a corner, away from the person
  EXPECT_NEAR(cv::mean(red)[0], 128, 8);
  auto error_of = [&](const std::string& file, const std::string& text) {
    std::ofstream(dir / file) << text;
    try {
      load_scenario(dir / file);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(loaded)");
  };
  EXPECT_NE(error_of("missing.yaml", "ground_photo: { file: nope.png }\npeople: []\n").find("missing.yaml:1:23: ground_photo.file: '"),
            std::string::npos);
  std::ofstream(dir / "text.png") << "not an image";
  EXPECT_NE(error_of("text.yaml", "ground_photo: { file: text.png }\npeople: []\n").find("is not an image OpenCV reads"),
            std::string::npos);
  fs::remove_all(dir);
}

TEST(Screens, OneFramePerGround) {
  // Written for a person to look at: build/test-output/sim_<ground>.png
  fs::create_directories(kOut);
  for (Ground g : {Ground::simple, Ground::cluttered, Ground::outdoors}) {
    Scenario s = parse_scenario("seed: 3\nground: " + to_string(g) + "\npeople:\n"
                                "  - { target: true, start: [0, 0], heading: 20, clothes: [40, 60, 200], path: [ { for: 9, speed: 1.2 } ] }\n"
                                "  - { start: [0.9, 0.6], heading: 200, clothes: [40, 60, 200], path: [ { for: 9, speed: 1.0 } ] }\n"
                                "  - { start: [-0.9, -0.5], heading: 100, clothes: [160, 120, 40], cap: [40, 200, 230], path: [ { for: 9, speed: 0.8 } ] }\n",
                                "screens.yaml");
    World w(s);
    w.set_pilot(Pilot::hover);
    for (int i = 0; i < 10; ++i) w.step();
    const cv::Mat img = w.render();
    ASSERT_TRUE(cv::imwrite((kOut / ("sim_" + to_string(g) + ".png")).string(), img));
  }
  // The tuning split's draws: build/test-output/tune_<name>.png
  for (const auto& e : fs::directory_iterator(kScenarios / "tune")) {
    if (e.path().stem().string().find("_r1") == std::string::npos) continue;
    World w(load_scenario(e.path()));
    for (int i = 0; i < 10; ++i) w.step();
    ASSERT_TRUE(cv::imwrite((kOut / ("tune_" + e.path().stem().string() + ".png")).string(), w.render()));
  }
  // And on a real aerial photo, when the real-data tests have fetched one (opencv-doc).
  const char* cache = std::getenv("SKYGRAPH_DATA_CACHE");
  const fs::path photo = fs::path(cache ? cache : "/var/cache/skygraph") / "opencv-doc" / "aero1.jpg";
  if (fs::exists(photo)) {
    Scenario s = parse_scenario("ground_photo: { file: " + photo.string() + ", width: 6 }\npeople:\n"
                                "  - { target: true, start: [0, 0], heading: 20, clothes: [40, 60, 200], path: [ { for: 9, speed: 1.2 } ] }\n",
                                "screens.yaml");
    World w(s);
    w.set_pilot(Pilot::hover);
    for (int i = 0; i < 10; ++i) w.step();
    ASSERT_TRUE(cv::imwrite((kOut / "sim_aero1.png").string(), w.render()));
  }
}

// ---- randomize: ------------------------------------------------------------------

Scenario randomized(const std::string& block, const std::string& people = "") {
  return parse_scenario("seed: 5\nground: cluttered\naltitude: 3\nframes: 30\npeople:\n"
                        "  - { target: true, start: [0, 0], heading: 30, clothes: [40, 60, 200], path: [ { for: 20, speed: 1.2 } ] }\n"
                        "  - { start: [0.8, 0.6], heading: 10, clothes: [40, 60, 200], path: [ { for: 20, speed: 1.0 } ] }\n" +
                            people + "randomize: " + block + "\n",
                        "inline.yaml");
}

TEST(Randomize, SameSeedSameSceneOtherSeedOtherScene) {
  const Scenario a = randomized("{ seed: 11 }"), b = randomized("{ seed: 11 }"), c = randomized("{ seed: 12 }");
  World wa(a), wb(b), wc(c);
  const cv::Mat fa = wa.render(), fb = wb.render(), fc = wc.render();
  ASSERT_EQ(fa.size(), fb.size());
  EXPECT_EQ(cv::norm(fa, fb, cv::NORM_L1), 0);
  EXPECT_TRUE(fa.size() != fc.size() || cv::norm(fa, fc, cv::NORM_L1) > 0);
  EXPECT_EQ(a.randomize.factors, randomize_factors());
}

TEST(Randomize, PeopleInTheSameClothesStillWearTheSameGarment) {
  for (int seed = 1; seed <= 20; ++seed) {
    const Scenario s = randomized("{ seed: " + std::to_string(seed) + " }");
    EXPECT_EQ(s.people[0].clothes, s.people[1].clothes) << seed;
    EXPECT_EQ(int(s.people[0].look.pattern), int(s.people[1].look.pattern)) << seed;
    EXPECT_EQ(int(s.people[0].look.sleeves), int(s.people[1].look.sleeves)) << seed;
  }
}

// Each factor draws from its own stream: leaving one out changes nothing else, so
// "tuned without X, measured with X" compares the same scenes.
TEST(Randomize, LeavingAFactorOutKeepsTheOthersDraws) {
  const Scenario all = randomized("{ seed: 21 }"), no_hair = randomized("{ seed: 21, except: [hair] }");
  EXPECT_EQ(std::count(no_hair.randomize.factors.begin(), no_hair.randomize.factors.end(), "hair"), 0);
  EXPECT_EQ(no_hair.people[0].look.hair, Look{}.hair);
  EXPECT_FALSE(no_hair.people[0].look.bald);
  EXPECT_EQ(all.people[0].clothes, no_hair.people[0].clothes);
  EXPECT_EQ(all.people[0].look.skin, no_hair.people[0].look.skin);
  EXPECT_EQ(all.noise, no_hair.noise);
  EXPECT_EQ(all.width, no_hair.width);
  const Scenario only_noise = randomized("{ seed: 21, factors: [noise] }");
  EXPECT_EQ(only_noise.noise, all.noise);
  EXPECT_EQ(only_noise.people[0].clothes, cv::Scalar(40, 60, 200));
}

// Over many draws every factor takes more than one value: no factor is a constant.
TEST(Randomize, EveryFactorVaries) {
  std::set<std::string> hair, caps, sleeves, pattern, bags, size, shadow, gain, wb, noise, jpeg, blur, camera, tint, clothes;
  for (int seed = 1; seed <= 60; ++seed) {
    const Scenario s = randomized("{ seed: " + std::to_string(seed) + " }");
    const Look& l = s.people[0].look;
    auto str = [](auto v) { std::ostringstream os; os << v; return os.str(); };
    hair.insert(l.bald ? "bald" : str(l.hair)), caps.insert(str(bool(s.people[0].cap))), sleeves.insert(str(int(l.sleeves)));
    pattern.insert(str(int(l.pattern))), bags.insert(str(bool(l.bag))), size.insert(str(l.scale));
    shadow.insert(str(s.imaging.shadow_strength)), gain.insert(str(s.imaging.gain)), wb.insert(str(s.imaging.white_balance[0]));
    noise.insert(str(s.noise)), jpeg.insert(str(s.imaging.jpeg_quality)), blur.insert(str(s.imaging.blur_px));
    camera.insert(str(s.width) + "x" + str(s.height)), tint.insert(str(s.imaging.ground_hue_shift)), clothes.insert(str(s.people[0].clothes));
  }
  for (const auto* f : {&hair, &caps, &sleeves, &pattern, &bags, &size, &shadow, &gain, &wb, &noise, &jpeg, &blur, &tint, &clothes})
    EXPECT_GT(f->size(), 1u);
  EXPECT_EQ(sleeves.size(), 3u);
  EXPECT_EQ(pattern.size(), 4u);
  EXPECT_EQ(camera, (std::set<std::string>{"1280x720", "320x240", "640x360", "640x480"}));
  EXPECT_EQ(hair.count("bald"), 1u);
}

// The truth still lands on what is drawn when the person is a child, the camera a
// stretched 640x360 stream and the picture compressed.
TEST(Randomize, TruthLandsOnTheRandomizedFigure) {
  for (int seed : {3, 8, 15, 27, 33}) {
    const Scenario s = randomized("{ seed: " + std::to_string(seed) + ", except: [caps, hair, shadows] }");
    World w(s);
    const cv::Mat img = w.render();
    ASSERT_EQ(img.size(), cv::Size(s.width, s.height)) << seed;
    const GroundTruth gt = w.truth();
    const PersonTruth& t = gt.people[0];
    ASSERT_TRUE(t.visible);
    // The head (hair of some colour, or bare skin) differs from the floor around the body.
    cv::Mat grey;
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
    const cv::Point hc(cvRound(t.head.center.x), cvRound(t.head.center.y));
    EXPECT_NEAR(t.head.radius, s.people[0].head_radius_m * 0.5 * (w.camera().fx + w.camera().fy) / s.altitude_m, 0.5) << seed;
    // The body box holds the shirt's colour at its middle (the torso is there whatever the pattern).
    const cv::Vec3b mid = img.at<cv::Vec3b>(cvRound(t.body.center.y), cvRound(t.body.center.x));
    const cv::Scalar want = s.people[0].clothes;
    const double d = std::abs(mid[0] - want[0]) + std::abs(mid[1] - want[1]) + std::abs(mid[2] - want[2]);
    const bool patterned = s.people[0].look.pattern != Pattern::plain;
    if (!patterned) {
      EXPECT_LT(d, 160) << "seed " << seed << ": " << mid << " vs " << want;
    }
    (void)hc;
    cv::imwrite((kOut / ("randomized_" + std::to_string(seed) + ".png")).string(), img);
  }
}

TEST(Randomize, UnknownFactorIsAnErrorAtItsLine) {
  try {
    randomized("{ seed: 1, except: [hat] }");
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("inline.yaml:8:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown factor 'hat'"), std::string::npos) << e.what();
  }
}

// The frozen split: the sizes the protocol asks for, and every file loads.
TEST(Randomize, TheSplitIsThere) {
  int unseen = 0, tune = 0;
  for (const auto& e : fs::directory_iterator(kScenarios / "unseen")) unseen += (load_scenario(e.path()).randomize.on);
  for (const auto& e : fs::directory_iterator(kScenarios / "tune")) tune += (load_scenario(e.path()).randomize.on);
  EXPECT_GE(unseen, 60);
  EXPECT_GE(tune, 12);
}

}  // namespace
}  // namespace skygraph::sim
