// Scenario files (graphs/scenarios/*.yaml): the world a run happens in.
//
//   scenario: cluttered_3m_one
//   seed: 7
//   ground: cluttered            # simple | cluttered | outdoors
//   ground_photo: { file: aero1.jpg, width: 40 }      # a real photo as the floor instead
//                                # (relative to this file; width in metres; mirrored tiles)
//   altitude: 3.0                # metres above the floor
//   frames: 600                  # length at fps
//   wind: { mean: [0.4, 0.1], gust: 0.8, shake: 0.6 }   # m/s, m/s, degrees
//   exposure_drift: 0.08         # relative gain swing
//   drone: { start: [0, 0], yaw: 90 }                  # default: over the target
//   drone: { profile: ardrone2_indoor, speed_per_deg: 0.2 }   # how it flies (profile.hpp)
//   goal: [10, 0]                # closed-loop courses
//   randomize: { seed: 3, except: [camera] }   # draw every appearance factor from seed 3
//                                # (factors: [..] lists which; except: [..] leaves some out)
//   people:
//     - { id: 1, target: true, start: [-1, 0], heading: 0, clothes: [40, 60, 200],
//         path: [ { for: 4, speed: 1.2 }, { turn: 90 }, { for: 3, speed: 1.2, turn_rate: 15 },
//                 { for: 2, speed: 0 }, { for: 6, speed: 1.3, zigzag: 40, period: 2 } ] }
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "profile.hpp"

namespace skygraph::sim {

enum class Ground { simple, cluttered, outdoors };

struct PathSegment {
  double duration_s = 0;     // for:
  double speed = 0;          // m/s
  double turn_rate = 0;      // deg/s, CCW positive
  double turn = 0;           // instant-ish turn (deg), done over 0.3 s before the segment
  double zigzag = 0;         // heading swing amplitude (deg)
  double period = 2;         // zigzag period (s)
};

// How a person looks from above. The defaults are the figure every hand-written scenario
// has always had: black hair, long sleeves in the shirt colour, plain shirt, adult size.
enum class Sleeves { long_sleeves, short_sleeves, bare_arms };
enum class Pattern { plain, stripes, checks, print };
struct Look {
  cv::Scalar hair{24, 22, 26};        // BGR; bald: the skin colour
  bool bald = false;
  cv::Scalar skin{135, 165, 215};
  Sleeves sleeves = Sleeves::long_sleeves;
  Pattern pattern = Pattern::plain;
  cv::Scalar pattern_colour{255, 255, 255};
  double pattern_scale_m = 0.06;      // stripe / check width
  std::optional<cv::Scalar> bag;      // backpack (or shoulder bag) colour
  bool backpack = true;
  double scale = 1;                   // body size: 0.7 a child, 1.1 a tall adult
};

struct PersonSpec {
  int id = 0;
  bool target = false;
  cv::Point2d start;        // metres
  double heading_deg = 0;   // world, CCW from +x
  cv::Scalar clothes{40, 60, 200};   // BGR
  std::optional<cv::Scalar> cap;      // BGR cap colour; none: dark hair
  double head_radius_m = 0.1;
  Look look;
  double start_s = 0;       // enters the world at this time
  std::vector<PathSegment> path;
};

struct Wind {
  cv::Point2d mean;   // m/s push on the drone
  double gust = 0;    // m/s standard deviation of gusts
  double shake = 0;   // camera shake amplitude, degrees
};

// The picture's making beyond the world: sun and shadows, light, camera processing.
struct Imaging {
  double shadow_strength = 0;        // 0: overcast (no cast shadows), up to ~0.6
  double sun_azimuth_deg = 0;        // where shadows fall (world CCW from +x)
  double shadow_length = 0.6;        // shadow offset per metre of height... in metres at body height
  double shadow_softness_m = 0.05;   // penumbra blur
  cv::Vec3d white_balance{1, 1, 1};  // per-channel gains (B, G, R)
  double gain = 1;                   // overall light level
  double light_gradient = 0;         // brightness falling off across the view (vignette / uneven light)
  double exposure_step = 0;          // auto-exposure jumps: relative size
  double exposure_period_s = 3;      // how often it may jump
  int jpeg_quality = 0;              // 0: no compression; else MJPEG-like artefacts at that quality
  double blur_px = 0;                // motion blur length (px) and direction
  double blur_angle_deg = 0;
  double ground_hue_shift = 0;       // floor recoloured: hue rotation (OpenCV units), saturation gain
  double ground_saturation = 1;
  bool square_pixels = false;        // a 16:9 sensor with square pixels (else the study's 4:3 view)
};

// The randomize: block: appearance factors drawn from a seed, so one file stands for many scenes.
struct Randomize {
  bool on = false;
  std::uint64_t seed = 0;
  std::vector<std::string> factors;  // which were drawn
};

// Every factor randomize: knows, in the order they are drawn.
const std::vector<std::string>& randomize_factors();

struct Scenario {
  std::filesystem::path file;
  std::string name;
  std::uint64_t seed = 1;
  Ground ground = Ground::simple;
  cv::Mat ground_photo;             // BGR; empty: the procedural ground
  double ground_photo_width_m = 40;
  double altitude_m = 3.0;
  int frames = 300;
  double fps = 30;
  int width = 640, height = 480;
  Wind wind;
  double exposure_drift = 0;
  double noise = 3.0;  // sensor noise sigma (grey levels)
  std::optional<cv::Point2d> drone_start;
  double drone_yaw_deg = 90;
  std::optional<double> drone_altitude_m;  // drone.altitude: where the drone starts, else `altitude`
  DroneProfile profile;
  std::optional<cv::Point2d> goal;
  std::vector<PersonSpec> people;
  Imaging imaging;
  Randomize randomize;
};

// Draws the factors of s.randomize into s (people's looks, imaging, noise, camera format).
void apply_randomize(Scenario& s);
// What was drawn, as YAML for a person reading a failure (sim.aerial_camera writes it to scene.yaml).
std::string describe_draws(const Scenario& s);

// Throws skygraph::Error "file:line:col: key: what is wrong" for anything invalid.
Scenario load_scenario(const std::filesystem::path& file);
Scenario parse_scenario(const std::string& text, const std::string& name);

std::string to_string(Ground g);

// Every key a profile YAML (and a scenario's drone: block) may set.
const std::vector<std::string>& profile_keys();

}  // namespace skygraph::sim
