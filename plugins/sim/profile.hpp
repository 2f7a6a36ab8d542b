// A drone's flight behaviour as the simulator models it: its speed map, lags, limits,
// firmware hover, picture and navdata timing. Named profiles, or YAML:
//
//   profile: ardrone2_indoor     # the base (default study)
//   speed_per_deg: 0.2           # any key below overrides it
//   picture_hz: 20
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace skygraph::sim {

// One drone's flight behaviour. Every value can be set in a scenario (`drone: { profile: NAME,
// key: value }`), a profile file, or `skygraph sim serve --profile`; `profile_keys()` lists them.
struct DroneProfile {
  std::string name = "study";
  // How a stick becomes a speed. curve: the study's measured speed curve (eq. 37, Fig. 28): the
  // smallest stick past the dead zone already moves at the minimum speed, full stick at
  // max_speed. tilt: the stick sets a tilt (stick x euler_angle_max) and the speed settles at
  // speed_per_deg x tilt, as an AR.Drone 2.0 does (drag grows with speed; no minimum speed).
  enum class Speed { curve, tilt } speed = Speed::curve;
  double max_speed = 5.0;        // m/s horizontal (18 km/h), curve model
  double speed_per_deg = 0.42;   // m/s per degree of tilt, tilt model
  double min_lateral = 0.735, min_forward = 0.8206, min_vertical = 0.1017, min_yaw = 9.10;  // curve model
  double dead_zone = 0.02;       // |stick| below this does nothing
  double euler_angle_max_deg = 12;  // control:euler_angle_max (0.2094 rad); a client may set it (5..30)
  double tau = 0.35;             // s, horizontal velocity lag (the drag's time constant)
  double tau_tilt = 0.12;        // s, attitude lag
  double tau_z = 0.25, tau_yaw = 0.2;
  double max_vz = 1.0;           // m/s at full gaz (control:control_vz_max)
  double max_yaw_rate = 100.0;   // deg/s at full yaw (control:control_yaw)
  bool firmware_hover = true;    // hover (or zero sticks) holds position on the bottom camera
  double hover_gain = 1.0;       // 1/s, how hard the firmware hover pulls back to where it began
  double wind_coupling = 0.3;    // fraction of the wind the drone's own hold does not cancel
  double max_altitude = 20;
  double takeoff_climb = 0.6;    // gaz of the firmware's own take-off climb
  double flight_minutes = 12;    // a full battery's flight (AR.Drone 2.0, 1000 mAh: about 12 min; Parrot's HD 1500 mAh: 18)
  // Pictures and navdata (sim.ardrone's streams; sim.aerial_camera's frames).
  double picture_hz = 30;        // pictures per second the bottom stream delivers
  double picture_jitter = 0;     // standard deviation of the picture interval, fraction of it
  double repeat = 0;             // chance a picture is the previous one again (new number, old pixels)
  double drop = 0;               // chance a picture is not delivered at all
  double navdata_hz = 15;        // 15 demo, 200 full
  double latency_s = 0;          // link latency: commands reach the motors this late
  double velocity_noise = 0.02;  // m/s, noise of the reported (optical-flow) velocity
};

// Named profiles: study, ardrone2_indoor, ardrone2_outdoor, sluggish, twitchy (drone.cpp says
// where each value comes from). Throws skygraph::Error naming the known ones.
DroneProfile named_profile(const std::string& name);
const std::vector<std::string>& profile_names();
// A profile NAME, or a YAML file (`profile: BASE` plus any keys) when it names one.
DroneProfile load_profile(const std::string& name_or_file);
// Whether a profile spec names a file (a path or a .yaml/.yml name) rather than a built-in profile.
bool names_profile_file(const std::string& spec);

// When the bottom stream delivers a picture: at picture_hz with jitter; some are the previous
// picture again (the encoder's skip frames), some never arrive.
//
//   PictureClock clock(profile, seed);
//   for (...) { world.step(); if (auto k = clock.at(world.time_s()); k != PictureClock::none) ... }
class PictureClock {
 public:
  enum Kind { none, fresh, repeat };
  PictureClock(const DroneProfile& p, std::uint64_t seed) : p_(p), state_(seed * 6364136223846793005ull + 1442695040888963407ull) {}
  Kind at(double t);

 private:
  double uniform();  // [0, 1)
  DroneProfile p_;
  std::uint64_t state_;
  double next_ = 0;
};

}  // namespace skygraph::sim
