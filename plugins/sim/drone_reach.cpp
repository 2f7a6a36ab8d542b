// How far off the picture's centre a walker gets who starts at 1.1 m/s right under a hovering
// drone, flown by a follower that knows where he is: from `react` seconds on it rolls toward him
// with the stick that holds his speed plus a P on the gap (full stick at first). A real chain
// reacts no sooner than the link latency plus one picture (the last column).
// The bottom camera is fixed to the hull: the roll that chases him also turns the camera away, so
// the image offset is fx (gap / h + tan roll). Half a 640 px picture is 320 px.
// Run: build/bin/drone_reach [ALTITUDE_M] [EULER_MAX_DEG]   (a row per profile and reaction time; the
// second sets every profile's control:euler_angle_max, as a client's CONFIG would)
#include <skygraph/camera.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "drone.hpp"

using namespace skygraph;

int main(int argc, char** argv) {
  const double h = argc > 1 ? std::atof(argv[1]) : 3.0, tilt = argc > 2 ? std::atof(argv[2]) : 0, walker = 1.1, dt = 1.0 / 200;
  const double fx = kBottomCamera.fx(640);
  std::printf("h = %.1f m; the picture's edge is 320 px off centre\n", h);
  std::printf("| profile | worst offset (px), reacting after 0 / 0.1 / 0.2 / 0.3 / 0.4 s | latency + one picture (s): offset |\n|---|---|---|\n");
  for (const auto& name : sim::profile_names()) {
    const sim::DroneProfile profile = sim::named_profile(name);
    if (name == "multicopter") continue;  // flown through an autopilot's velocity loop (sim.mavlink), not sticks
    const double least = profile.latency_s + 1 / profile.picture_hz;
    std::printf("| %s |", name.c_str());
    for (double react : {0.0, 0.1, 0.2, 0.3, 0.4, least}) {
      if (react == least) std::printf(" | %.2f:", least);
      sim::DronePose start;
      start.z = h, start.yaw_deg = 90;  // heading +y: its right is +x, the way he walks
      sim::DroneModel d(start, sim::Wind{}, 1, profile);
      if (tilt > 0) d.configure("control:euler_angle_max", tilt * CV_PI / 180);
      double worst = 0;
      for (double t = 0; t < 6; t += dt) {
        const double gap = walker * t - d.pose().xy.x;
        Command c;
        if (t >= react) c.roll = float(std::clamp(d.stick_for(0, walker) + 1.5 * gap, -1.0, 1.0));
        d.command(c);
        d.step(dt);
        worst = std::max(worst, std::abs(fx * (gap / h + std::tan(d.pose().roll_deg * CV_PI / 180))));
      }
      std::printf(" %.0f", worst);
    }
    std::printf(" |\n");
  }
}
