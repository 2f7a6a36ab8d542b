#include "recording.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace skygraph::io {

namespace fs = std::filesystem;

namespace {
// Rows of a CSV with a header, each as column -> value; errors name file:line and column.
template <class F>
void read_csv(const fs::path& file, const std::vector<std::string>& need, F&& row) {
  std::ifstream in(file);
  if (!in) throw Error("cannot read " + file.string());
  std::string line;
  if (!std::getline(in, line)) throw Error(file.string() + ":1: empty file, expected a header");
  std::vector<std::string> cols;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
  for (const auto& n : need)
    if (std::find(cols.begin(), cols.end(), n) == cols.end())
      throw Error(file.string() + ":1: missing column '" + n + "'");
  std::map<std::string, double> v;
  for (int ln = 2; std::getline(in, line); ++ln) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    size_t k = 0;
    for (std::string c; std::getline(ss, c, ','); ++k) {
      if (k >= cols.size()) throw Error(file.string() + ":" + std::to_string(ln) + ": more fields than the header has");
      char* end = nullptr;
      const double x = std::strtod(c.c_str(), &end);
      if (end == c.c_str() || *end != '\0' || !std::isfinite(x))
        throw Error(file.string() + ":" + std::to_string(ln) + ": column '" + cols[k] + "': '" + c + "' is not a number");
      v[cols[k]] = x;
    }
    if (k < cols.size()) throw Error(file.string() + ":" + std::to_string(ln) + ": " + std::to_string(k) + " fields, header has " + std::to_string(cols.size()));
    row(v);
  }
}
}  // namespace

void RecordingSource::open(const RunInfo& run) {
  if (param(kPath).empty()) throw Error("param 'path' is empty: give a folder with video.avi and truth.csv");
  const fs::path dir = run.input_file(param(kPath));
  if (!fs::is_directory(dir)) throw Error("recording '" + dir.string() + "' is not a folder");
  fs::path video;
  for (const char* name : {"video.avi", "video.mp4", "video.mkv"})
    if (fs::exists(dir / name)) video = dir / name;
  if (video.empty()) throw Error("recording '" + dir.string() + "' has no video.avi, video.mp4 or video.mkv");
  if (!cap_.open(video.string(), cv::CAP_FFMPEG)) throw Error("cannot open video '" + video.string() + "'");
  fps_ = cap_.get(cv::CAP_PROP_FPS) > 0 ? cap_.get(cv::CAP_PROP_FPS) : param(kFps);
  read_csv(dir / "truth.csv",
           {"frame", "person_id", "is_target", "visible", "head_x", "head_y", "head_r", "body_cx", "body_cy", "body_w",
            "body_h", "body_angle_deg", "direction_deg", "moving"},
           [&](auto& v) {
             const auto f = std::int64_t(v["frame"]);
             PersonTruth p;
             p.person_id = int(v["person_id"]);
             p.is_target = v["is_target"] != 0, p.visible = v["visible"] != 0, p.moving = v["moving"] != 0;
             p.head = Circle{{float(v["head_x"]), float(v["head_y"])}, float(v["head_r"]), 1};
             // truth.csv's angle is counter-clockwise with y up; OpenCV's is clockwise.
             p.body = cv::RotatedRect({float(v["body_cx"]), float(v["body_cy"])}, {float(v["body_w"]), float(v["body_h"])},
                                      -float(v["body_angle_deg"]));
             p.direction_deg = v["direction_deg"];
             auto& gt = truth_[f];
             gt.frame = f;
             gt.people.push_back(p);
           });
  if (fs::exists(dir / "drone_truth.csv"))
    read_csv(dir / "drone_truth.csv", {"frame", "z_m", "yaw_deg"}, [&](auto& v) {
      DroneState s;
      s.flying = true;
      s.altitude_m = v["z_m"];
      s.yaw_deg = v["yaw_deg"];
      drone_[std::int64_t(v["frame"])] = s;
      auto& gt = truth_[std::int64_t(v["frame"])];
      gt.drone_z_m = v["z_m"], gt.drone_yaw_deg = v["yaw_deg"];
      gt.drone_x_m = v.count("x_m") ? v["x_m"] : 0, gt.drone_y_m = v.count("y_m") ? v["y_m"] : 0;
    });
}

void RecordingSource::process(Context& ctx) {
  cv::Mat img;
  if (!cap_.read(img) || img.empty()) return ctx.end_of_stream();
  const double t = double(n_) / fps_;
  ctx.emit(kFrame, Frame{img, n_, t});
  DroneState s;
  s.flying = true;
  s.altitude_m = param(kAltitude);
  if (auto it = drone_.find(n_); it != drone_.end()) s = it->second;
  ctx.emit(kState, s);
  GroundTruth gt;
  if (auto it = truth_.find(n_); it != truth_.end()) gt = it->second;
  gt.frame = n_, gt.time_s = t;
  ctx.emit(kTruth, std::move(gt));
  ++n_;
}

}  // namespace skygraph::io
