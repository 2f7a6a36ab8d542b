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
//   goal: [10, 0]                # closed-loop courses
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

struct PersonSpec {
  int id = 0;
  bool target = false;
  cv::Point2d start;        // metres
  double heading_deg = 0;   // world, CCW from +x
  cv::Scalar clothes{40, 60, 200};   // BGR
  std::optional<cv::Scalar> cap;      // BGR cap colour; none: dark hair
  double head_radius_m = 0.1;
  double start_s = 0;       // enters the world at this time
  std::vector<PathSegment> path;
};

struct Wind {
  cv::Point2d mean;   // m/s push on the drone
  double gust = 0;    // m/s standard deviation of gusts
  double shake = 0;   // camera shake amplitude, degrees
};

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
  std::optional<cv::Point2d> goal;
  std::vector<PersonSpec> people;
};

// Throws skygraph::Error "file:line:col: key: what is wrong" for anything invalid.
Scenario load_scenario(const std::filesystem::path& file);
Scenario parse_scenario(const std::string& text, const std::string& name);

std::string to_string(Ground g);

}  // namespace skygraph::sim
