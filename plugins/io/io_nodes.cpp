#include "io_nodes.hpp"
#include "recording.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <chrono>
#include <iostream>

#include <unistd.h>

namespace skygraph::io {

namespace fs = std::filesystem;

void VideoSource::open(const RunInfo& run) {
  const std::string p = param(kPath);
  if (p.empty()) throw Error("param 'path' is empty: give a video file, an image folder or a camera index");
  if (!p.empty() && std::all_of(p.begin(), p.end(), ::isdigit)) {
    path_ = "camera " + p;
    if (!cap_.open(std::stoi(p))) throw Error("cannot open camera " + p);
  } else {
    const fs::path f = run.input_file(p);
    path_ = f.string();
    if (fs::is_directory(f)) {
      for (const auto& e : fs::directory_iterator(f)) {
        auto ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
        if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff")
          images_.push_back(e.path().string());
      }
      std::sort(images_.begin(), images_.end());
      if (images_.empty()) throw Error("image folder '" + path_ + "' has no images (.png .jpg .bmp .tif)");
    } else {
      if (!fs::exists(f)) throw Error("video file '" + path_ + "' does not exist");
      // FFmpeg (libavcodec) for files, then OpenCV's image-sequence reader
      // ("img_%04d.png"); never the camera backends, which probe USB devices.
      if (!cap_.open(path_, cv::CAP_FFMPEG) && !cap_.open(path_, cv::CAP_IMAGES)) throw Error("cannot open video '" + path_ + "' (not a format OpenCV/FFmpeg reads?)");
      const double r = cap_.get(cv::CAP_PROP_FPS);
      if (r > 0 && std::isfinite(r)) fps_ = r;
    }
  }
  if (param(kFps) > 0) fps_ = param(kFps);
  total_ = !images_.empty() ? std::int64_t(images_.size()) : std::int64_t(std::max(0.0, cap_.get(cv::CAP_PROP_FRAME_COUNT)));
  if (param(kFrames) > 0) total_ = total_ > 0 ? std::min<std::int64_t>(total_, param(kFrames)) : param(kFrames);
  bar_ = param(kProgress) && total_ > 0 && ::isatty(STDERR_FILENO);
}

namespace {
double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
}  // namespace

void VideoSource::draw(bool final) {
  const double t = now_s();
  if (t0_ == 0) t0_ = t;
  if (!final && t - last_draw_ < 0.25) return;
  last_draw_ = t;
  const double rate = n_ > 0 && t > t0_ ? double(n_) / (t - t0_) : 0;
  const double eta = rate > 0 ? double(total_ - n_) / rate : 0;
  const int width = 30, done = total_ > 0 ? int(width * std::min<std::int64_t>(n_, total_) / total_) : 0;
  std::fprintf(stderr, "\r[%s%s] %lld/%lld frames  %.1f fps  ETA %.0f s ", std::string(size_t(done), '#').c_str(),
               std::string(size_t(width - done), '.').c_str(), static_cast<long long>(n_), static_cast<long long>(total_),
               rate, eta);
  if (final) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

void VideoSource::close() {
  if (bar_ && n_ > 0) draw(true);
  bar_ = false;
}

void VideoSource::process(Context& ctx) {
  if (param(kFrames) > 0 && n_ >= param(kFrames)) return ctx.end_of_stream();
  cv::Mat img;
  while (true) {
    if (!images_.empty()) {
      if (size_t(n_ + bad_) >= images_.size()) return ctx.end_of_stream();
      img = cv::imread(images_[size_t(n_ + bad_)], cv::IMREAD_COLOR);
    } else if (!cap_.read(img)) {
      // The container said how many frames it holds: ending early is a cut file, and the
      // user should know the run saw less than the video.
      if (total_ > 0 && n_ + bad_ < total_)
        std::cerr << "warning: " << path_ << ": the stream ended after " << (n_ + bad_) << " of " << total_
                  << " frames (file truncated?)\n";
      return ctx.end_of_stream();
    }
    if (!img.empty()) break;
    // A damaged frame is counted and skipped; the stream goes on.
    ++bad_, ++bad_in_row_;
    std::cerr << "warning: " << path_ << ": frame " << (n_ + bad_ - 1) << " could not be decoded; skipped (" << bad_
              << " so far)\n";
    if (images_.empty() && bad_in_row_ > 100) throw Error(path_ + ": more than 100 undecodable frames in a row");
  }
  bad_in_row_ = 0;
  ctx.emit(kFrame, Frame{img, n_, double(n_) / fps_});
  ++n_;
  if (bar_) draw(false);
}

void VideoWriter::open(const RunInfo& run) { path_ = run.output_file(param(kFile)).string(); }

void VideoWriter::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  if (f.image.empty()) return;
  if (!w_.isOpened()) {  // the size is known from the first frame
    const auto c = param(kCodec);
    if (!w_.open(path_, cv::VideoWriter::fourcc(c[0], c[1], c[2], c[3]), param(kFps), f.image.size(), f.image.channels() == 3))
      throw Error("cannot write video '" + path_ + "' with codec " + c);
  }
  w_.write(f.image);
}

void VideoWriter::close() { w_.release(); }

void TruthCsv::open(const RunInfo& run) {
  const auto p = run.output_file(param(kFile));
  people_.open(p);
  people_ << "frame,person_id,is_target,visible,head_x,head_y,head_r,body_cx,body_cy,body_w,body_h,body_angle_deg,"
             "direction_deg,moving\n";
  if (!param(kDroneFile).empty()) {
    const auto d = run.output_file(param(kDroneFile));
    drone_.open(d);
    drone_ << "frame,time_s,x_m,y_m,z_m,yaw_deg,u_x,u_y,u_0,v_x,v_y,v_0\n";
  }
}

void TruthCsv::process(Context& ctx) {
  const GroundTruth& gt = ctx.get(kTruth);
  char buf[512];
  for (const auto& p : gt.people) {
    // body_angle_deg: the shoulder line, counter-clockwise from +x with y up, in [0, 180).
    const double ang = std::fmod(std::fmod(-double(p.body.angle), 180.0) + 180.0, 180.0);
    std::snprintf(buf, sizeof buf, "%lld,%d,%d,%d,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%d\n",
                  static_cast<long long>(gt.frame), p.person_id, int(p.is_target), int(p.visible), p.head.center.x,
                  p.head.center.y, p.head.radius, p.body.center.x, p.body.center.y, p.body.size.width,
                  p.body.size.height, ang, p.direction_deg, int(p.moving));
    people_ << buf;
  }
  people_.check();
  if (drone_.is_open()) {
    std::snprintf(buf, sizeof buf, "%lld,%.4f,%.4f,%.4f,%.4f,%.2f", static_cast<long long>(gt.frame), gt.time_s,
                  gt.drone_x_m, gt.drone_y_m, gt.drone_z_m, gt.drone_yaw_deg);
    drone_ << buf;
    for (double a : gt.view) {  // empty when the view is not known (a recording without it)
      if (gt.has_view) std::snprintf(buf, sizeof buf, ",%.6g", std::abs(a) < 1e-9 ? 0.0 : a);  // no -1.3e-13
      drone_ << (gt.has_view ? buf : ",");
    }
    drone_ << "\n";
    drone_.check();
  }
}

void TruthCsv::close() {
  people_.close();
  drone_.close();
}

void FlightCsv::open(const RunInfo& run) {
  const auto p = run.output_file(param(kFile));
  out_.open(p);
  t0_ = std::chrono::steady_clock::now();
  out_ << "frame,time_s,state,action,roll,pitch,gaz,yaw,flying,altitude_m,yaw_deg,vx_mps,vy_mps,battery_pct,roll_deg,pitch_deg,max_tilt_deg\n";
}

void FlightCsv::process(Context& ctx) {
  const Command& c = ctx.get(kCommand);
  const Frame* f = ctx.try_get(kFrame);
  static const char* actions[] = {"none", "takeoff", "land", "hover", "emergency"};
  char buf[320];
  DroneState s;
  if (const DroneState* st = ctx.try_get(kState)) s = *st;
  std::snprintf(buf, sizeof buf, "%lld,%.4f,%s,%s,%.4f,%.4f,%.4f,%.4f,%d,%.3f,%.2f,%.3f,%.3f,%.1f,%.2f,%.2f,%.1f\n",
                static_cast<long long>(f ? f->index : n_),
                // In a control thread without frames: when the command was logged (real time).
                f ? f->time_s : std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(), c.state.empty() ? "-" : c.state.c_str(),
                actions[int(c.action)], c.roll, c.pitch, c.gaz, c.yaw, int(s.flying), s.altitude_m, s.yaw_deg, s.vx_mps,
                s.vy_mps, s.battery_pct, s.roll_deg, s.pitch_deg, c.max_tilt_deg);
  out_ << buf;
  out_.check();
  ++n_;
}

void TargetsCsv::open(const RunInfo& run) {
  const auto p = run.output_file(param(kFile));
  out_.open(p);
  out_ << "frame,present,head_x,head_y,head_r,body_cx,body_cy,body_w,body_h,body_angle_deg,direction_deg\n";
}

void TargetsCsv::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  const Target* t = ctx.try_get(kTarget);
  if (!t || !t->present) {
    out_ << f.index << ",0,,,,,,,,,\n";
    return out_.check();
  }
  // body_w is the shoulder (long) side; its angle counter-clockwise from +x, y up, in [0, 180).
  const cv::RotatedRect& b = t->body;
  const bool wide = b.size.width >= b.size.height;
  const double along = b.angle + (wide ? 0 : 90);
  const double ang = std::fmod(std::fmod(-along, 180.0) + 180.0, 180.0);
  char buf[320];
  std::snprintf(buf, sizeof buf, "%lld,1,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f\n", static_cast<long long>(f.index),
                t->head.center.x, t->head.center.y, t->head.radius, b.center.x, b.center.y,
                wide ? b.size.width : b.size.height, wide ? b.size.height : b.size.width, ang, t->direction_deg);
  out_ << buf;
  out_.check();
}

void MotCsv::open(const RunInfo& run) {
  const auto p = run.output_file(param(kFile));
  out_.open(p);
}

void MotCsv::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  const Target* t = ctx.try_get(kTarget);
  if (!t || !t->present) return;  // MOT lists only the tracks that exist in a frame
  const cv::Rect2f b = t->body.boundingRect2f();
  char buf[160];
  std::snprintf(buf, sizeof buf, "%lld,1,%.2f,%.2f,%.2f,%.2f,1,-1,-1,-1\n", static_cast<long long>(f.index + 1), b.x, b.y,
                b.width, b.height);
  out_ << buf;
  out_.check();
}

void draw_overlay(cv::Mat& img, std::int64_t frame, const Target* t, const Prediction* p, const Command* c,
                  const std::string& extra) {
  const cv::Scalar green(60, 220, 60), amber(0, 190, 255), white(255, 255, 255);
  std::string text = "frame " + std::to_string(frame);
  if (t && t->present) {
    cv::circle(img, t->head.center, cvRound(t->head.radius), green, 2, cv::LINE_AA);
    cv::Point2f pts[4];
    t->body.points(pts);
    for (int i = 0; i < 4; ++i) cv::line(img, pts[i], pts[(i + 1) % 4], green, 2, cv::LINE_AA);
    const double a = t->direction_deg * CV_PI / 180;
    const cv::Point2f tip = t->body.center + cv::Point2f(float(std::cos(a)), float(-std::sin(a))) * 60.f;
    cv::arrowedLine(img, t->body.center, tip, amber, 2, cv::LINE_AA, 0, 0.25);
    char buf[64];
    std::snprintf(buf, sizeof buf, "  dir %.0f", t->direction_deg);
    text += buf;
  } else if (t) {
    text += "  LOST N=" + std::to_string(t->missing);
  }
  if (p) cv::drawMarker(img, p->position, amber, cv::MARKER_CROSS, 16, 2);
  if (c && !c->state.empty()) text += "  " + c->state;
  if (!extra.empty()) text += "  " + extra;
  cv::putText(img, text, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, text, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, white, 1, cv::LINE_AA);
}

void OverlayVideo::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  if (f.image.empty()) return;
  cv::Mat img = f.image.clone();  // drawing must not touch the shared frame
  draw_overlay(img, f.index, ctx.try_get(kTarget), ctx.try_get(kPrediction), ctx.try_get(kCommand));
  if (!w_.isOpened()) {
    const auto c = param(kCodec);
    if (!w_.open(path_, cv::VideoWriter::fourcc(c[0], c[1], c[2], c[3]), param(kFps), img.size(), true))
      throw Error("cannot write video '" + path_ + "' with codec " + c);
  }
  w_.write(img);
}

}  // namespace skygraph::io

SKYGRAPH_PLUGIN(skygraph::io::RecordingSource, skygraph::io::FlightCsv, skygraph::io::MotCsv, skygraph::io::OverlayVideo, skygraph::io::Display, skygraph::io::VideoSource, skygraph::io::VideoWriter, skygraph::io::TruthCsv, skygraph::io::TargetsCsv)
