#include "recording.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace skygraph::io {

namespace fs = std::filesystem;

namespace {
// Rows of a CSV with a header, each as column -> value (empty fields left out: read as 0); errors
// name file:line and column.
template <class F>
void read_rows(const fs::path& file, const std::vector<std::string>& need, F&& row) {
  const CsvFile t = read_csv(file);
  for (const auto& n : need) t.require(n);
  std::map<std::string, double> v;
  for (const auto& r : t.rows) {
    v.clear();
    for (size_t k = 0; k < t.header.size(); ++k)
      if (r.fields[k].find_first_not_of(" \t") != std::string::npos) v[t.header[k]] = t.number(r, int(k));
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
  read_rows(dir / "truth.csv",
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
    read_rows(dir / "drone_truth.csv", {"frame", "z_m", "yaw_deg"}, [&](auto& v) {
      DroneState s;
      s.flying = true;
      s.altitude_m = v["z_m"];
      s.yaw_deg = v["yaw_deg"];
      drone_[std::int64_t(v["frame"])] = s;
      rows_.emplace_back(std::int64_t(v["frame"]), v.count("time_s") ? v["time_s"] : NAN);
      auto& gt = truth_[std::int64_t(v["frame"])];
      gt.drone_z_m = v["z_m"], gt.drone_yaw_deg = v["yaw_deg"];
      gt.drone_x_m = v.count("x_m") ? v["x_m"] : 0, gt.drone_y_m = v.count("y_m") ? v["y_m"] : 0;
      if (v.count("u_x") && v.count("v_0")) {  // the view, when the recording has it (skygraph sim render writes it)
        const char* k[] = {"u_x", "u_y", "u_0", "v_x", "v_y", "v_0"};
        for (size_t i = 0; i < 6; ++i) gt.view[i] = v.count(k[i]) ? v[k[i]] : 0;
        gt.has_view = true;
      }
    });
}

void RecordingSource::process(Context& ctx) {
  cv::Mat img;
  if (!cap_.read(img) || img.empty()) return ctx.end_of_stream();
  // The n-th picture is drone_truth.csv's n-th row (its frame number and time); else frame n at fps.
  const bool row = size_t(n_) < rows_.size();
  const std::int64_t f = row ? rows_[size_t(n_)].first : n_;
  const double t = row && std::isfinite(rows_[size_t(n_)].second) ? rows_[size_t(n_)].second : double(n_) / fps_;
  ctx.emit(kFrame, Frame{img, f, t});
  if (auto it = drone_.find(f); it != drone_.end()) {
    ctx.emit(kState, it->second);
  } else if (const double alt = number_or(param(kAltitude), -1); alt > 0) {
    DroneState s;
    s.flying = true;
    s.altitude_m = alt;
    ctx.emit(kState, s);
  }
  GroundTruth gt;
  if (auto it = truth_.find(f); it != truth_.end()) gt = it->second;
  gt.frame = f, gt.time_s = t;
  ctx.emit(kTruth, std::move(gt));
  ++n_;
}

}  // namespace skygraph::io
