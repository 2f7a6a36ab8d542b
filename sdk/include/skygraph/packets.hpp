// The packet types every plugin shares. Image coordinates are pixels, origin
// top-left, x right, y down; angles in degrees, 0 = +x, counter-clockwise
// (90 = up on screen), as in the design's targets.csv.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "skygraph/packet.hpp"

namespace skygraph {

// A camera image. cv::Mat is reference counted: the pixels are shared, not copied.
struct Frame {
  cv::Mat image;
  std::int64_t index = 0;  // frame number in its stream
  double time_s = 0;       // capture time, seconds from stream start
};

struct Scalar {
  double value = 0;
};

struct Circle {
  cv::Point2f center;
  float radius = 0;
  float score = 0;  // detector-specific similarity, higher is better
};

// Pixel height / width of a picture's content: 1 square; about 0.75 for a 4:3 camera stretched
// into 16:9 (the AR.Drone 2 bottom stream). A circle on the ground is then an ellipse, and a
// rectangle's image size depends on its angle (vision's image_size / square_size). Sizes in
// packets (radius, model sizes) are in the picture's x pixels.

// Head candidates of one frame, best first.
struct Circles {
  std::vector<Circle> items;
  double pixel_aspect = 1;  // the one the heads were found with
};

// A tracked region and its colour model: the clothes (hue) or the head (brightness).
struct BodyRegion {
  cv::RotatedRect box;                // minimum-area rectangle (OpenCV angle convention)
  std::vector<cv::Point2f> contour;   // the snake's contour, when it came from one
  cv::Mat histogram;                  // 1-D CV_32F model over `channel`, normalised to max 255
  int channel = 0;                    // HSV channel of the model: 0 hue, 2 value (brightness)
  cv::Scalar mean_bgr;                // mean colour of the region's model pixels
  double sigma_bgr = 0;               // spread of those pixels (BGR Euclidean)
  double model_value = 0;             // the model's main mode (hue or brightness)
  // P(region | colour) against its surroundings at acquisition, over joint HSV: a 3-D CV_32F
  // histogram (vision::kJoint bins), 0..255, 128 where neither was seen. Empty: not learned.
  // One channel alone cannot tell a teal shirt from a light-blue floor; hue, saturation
  // and value together can.
  cv::Mat colours;
  double pixel_aspect = 1;  // of the picture the region was measured in
};

// The particular person: one row of targets.csv.
struct Target {
  bool present = false;
  Circle head;
  cv::RotatedRect body;
  double direction_deg = 0;  // walking direction in the image, [0, 360)
  int missing = 0;           // consecutive frames without the target (N)
  double pixel_aspect = 1;   // of the picture the target was measured in
};

struct Prediction {
  cv::Point2f position;
  double direction_deg = 0;
  cv::Point2f velocity;  // px per frame
  bool predicted_only = false;  // true while the target is lost
};

// Drone command, each axis in [-1, 1] of the drone's maximum (the AR.Drone's PCMD signs):
//   roll  + right, - left          (fraction of control:euler_angle_max)
//   pitch + nose up = backwards, - nose down = forwards
//   gaz   + climb, - descend        (fraction of control:control_vz_max)
//   yaw   + clockwise seen from above, - counter-clockwise (fraction of control:control_yaw)
// An action other than none carries no sticks; hover is the firmware's position hold.
// max_tilt_deg > 0 asks the drone for that control:euler_angle_max (5-30 deg: what full roll or
// pitch means); it is level-triggered like REF (sent with every command, applied when it changes);
// 0 leaves the drone's own setting.
//
// The same wish as velocities, for links to autopilots that fly velocity setpoints (MAVLink),
// in the drone's body frame when has_velocity is set (a controller that only thinks in sticks
// leaves it false, and such a link maps the sticks):
//   vx_mps + forwards, vy_mps + right, vz_mps + up (m/s); yaw_rate_dps + clockwise seen from above
struct Command {
  enum class Action { none, takeoff, land, hover, emergency };
  Action action = Action::none;
  float roll = 0, pitch = 0, gaz = 0, yaw = 0;
  float max_tilt_deg = 0;
  bool has_velocity = false;
  float vx_mps = 0, vy_mps = 0, vz_mps = 0, yaw_rate_dps = 0;
  std::string state;  // controller state for logs (hover, rotate, search, ...)
};

// What the drone reports (AR.Drone navdata conventions), in its own body frame:
//   roll_deg  + right side down; pitch_deg + nose up (forward flight tilts it negative)
//   yaw_deg   heading, + clockwise seen from above, from where it started
//   vx_mps    + forwards, vy_mps + to the right (over the ground: the bottom camera's
//             optical flow), vz_mps + up; altitude_m above the floor (ultrasound)
struct DroneState {
  bool flying = false;
  double altitude_m = 0;
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
  double vx_mps = 0, vy_mps = 0, vz_mps = 0;
  double battery_pct = 100;
  std::uint32_t state_bits = 0;
};

// One row of truth.csv.
struct PersonTruth {
  int person_id = 0;
  bool is_target = false;
  bool visible = false;
  bool moving = false;
  Circle head;
  cv::RotatedRect body;
  double direction_deg = 0;
};

struct GroundTruth {
  std::int64_t frame = 0;
  std::vector<PersonTruth> people;
  // The drone's true pose (world metres, heading CCW from +x), when known.
  double drone_x_m = 0, drone_y_m = 0, drone_z_m = 0, drone_yaw_deg = 0;
  // The camera's view of the floor, when known: image pixels from world metres,
  // u = view[0] x + view[1] y + view[2], v = view[3] x + view[4] y + view[5] (the lean included):
  // what turns image positions back into ground paths (skygraph report's trajectory).
  std::array<double, 6> view{};
  bool has_view = false;
  double time_s = 0;
};

}  // namespace skygraph

SKYGRAPH_PACKET_TYPE(skygraph::Frame, "Frame");
SKYGRAPH_PACKET_TYPE(skygraph::Scalar, "Scalar");
SKYGRAPH_PACKET_TYPE(skygraph::Circles, "Circles");
SKYGRAPH_PACKET_TYPE(skygraph::BodyRegion, "BodyRegion");
SKYGRAPH_PACKET_TYPE(skygraph::Target, "Target");
SKYGRAPH_PACKET_TYPE(skygraph::Prediction, "Prediction");
SKYGRAPH_PACKET_TYPE(skygraph::Command, "Command");
SKYGRAPH_PACKET_TYPE(skygraph::DroneState, "DroneState");
SKYGRAPH_PACKET_TYPE(skygraph::GroundTruth, "GroundTruth");
