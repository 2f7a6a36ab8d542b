#pragma once

#include <chrono>

#include <skygraph/skygraph.hpp>

#include <opencv2/videoio.hpp>

#include <fstream>

namespace skygraph::io {

// Frames from a video file cv::VideoCapture opens, a folder of images (sorted by
// name), or a camera index ("0").
class VideoSource : public Node {
 public:
  static constexpr Output<Frame> kFrame{"frame", "decoded BGR frame"};
  static constexpr Param<std::string> kPath{"path", "", "video file, image folder, or camera index", existing_path_or_camera()};
  static constexpr Param<int> kFrames{"frames", 0, "stop after this many frames (0: to the end)", at_least(0)};
  static constexpr Param<double> kFps{"fps", 0.0, "timestamps at this rate (0: the file's rate, else 30)", at_least(0)};
  static constexpr Param<bool> kProgress{"progress", true, "progress bar on the terminal (frames, fps, ETA; never when stderr is not a TTY)"};
  static NodeSpec spec() {
    return skygraph::spec("io.video", Kind::source, "Video file, image folder or camera", kFrame, kPath, kFrames, kFps,
                          kProgress);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override;

 private:
  cv::VideoCapture cap_;
  std::vector<std::string> images_;
  std::string path_;
  double fps_ = 30;
  std::int64_t n_ = 0, bad_ = 0, bad_in_row_ = 0, total_ = 0;
  bool bar_ = false;
  double t0_ = 0, last_draw_ = 0;
  void draw(bool final);
};

// Writes frames to a video file (MJPG AVI by default; FFV1 for lossless).
class VideoWriter : public Node {
 public:
  static constexpr Input<Frame> kFrame{"frame", "frames to write"};
  static constexpr Param<std::string> kFile{"file", "video.avi", "output file (relative to --out)"};
  static constexpr Param<std::string> kCodec{"codec", "MJPG", "FourCC", one_of("MJPG|FFV1|XVID|mp4v")};
  static constexpr Param<double> kFps{"fps", 30.0, "frame rate written in the file", range(1, 240)};
  static NodeSpec spec() {
    return skygraph::spec("io.video_writer", Kind::sink, "Frames to a video file", kFrame, kFile, kCodec, kFps);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override;

 private:
  cv::VideoWriter w_;
  std::string path_;
};

// Ground truth as truth.csv (one row per person per frame) and the drone's true path.
class TruthCsv : public Node {
 public:
  static constexpr Input<GroundTruth> kTruth{"truth", "ground truth of each frame"};
  static constexpr Param<std::string> kFile{"file", "truth.csv", "people (relative to --out)"};
  static constexpr Param<std::string> kDroneFile{"drone_file", "drone_truth.csv", "drone pose per frame (\"\": none)"};
  static NodeSpec spec() {
    return skygraph::spec("io.truth_csv", Kind::sink, "Ground truth to truth.csv in the design's columns", kTruth, kFile,
                          kDroneFile);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override;

 private:
  OutputFile people_, drone_;
};

// The design's targets.csv: one row per frame, empty fields while the target is absent.
class TargetsCsv : public Node {
 public:
  static constexpr Input<Frame> kFrame{"frame", "one row per frame"};
  static constexpr OptionalInput<Target> kTarget{"target", "the target (absent or not present: empty row)"};
  static constexpr Param<std::string> kFile{"file", "targets.csv", "output CSV (relative to --out)"};
  static NodeSpec spec() {
    return skygraph::spec("io.targets_csv", Kind::sink, "Targets to targets.csv in the design's columns", kFrame,
                          kTarget, kFile);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override { out_.close(); }

 private:
  OutputFile out_;
};

// The controller's state and sticks with what the drone reported (its estimated path),
// one row per command: flight.csv.
class FlightCsv : public Node {
 public:
  static constexpr Input<Command> kCommand{"command", "the controller's output"};
  static constexpr OptionalInput<DroneState> kState{"state", "what the drone reported at that tick"};
  static constexpr OptionalInput<Frame> kFrame{"frame", "frame number and time (without it: row number, seconds since the start)"};
  static constexpr Param<std::string> kFile{"file", "flight.csv", "output CSV (relative to --out)"};
  static NodeSpec spec() {
    return skygraph::spec("io.flight_csv", Kind::sink, "Controller states, commands and navdata to flight.csv",
                          kCommand, kState, kFrame, kFile);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override { out_.close(); }

 private:
  OutputFile out_;
  std::int64_t n_ = 0;
  std::chrono::steady_clock::time_point t0_;
};

// MOTChallenge rows (frame,id,bb_left,bb_top,bb_width,bb_height,conf,x,y,z; frames
// 1-based) for the tracked person(s): the body box, axis-aligned.
class MotCsv : public Node {
 public:
  static constexpr Input<Frame> kFrame{"frame", "frame numbering"};
  static constexpr OptionalInput<Target> kTarget{"target", "the tracked target (id 1)"};
  static constexpr Param<std::string> kFile{"file", "tracks.txt", "output (relative to --out)"};
  static NodeSpec spec() {
    return skygraph::spec("io.mot_csv", Kind::sink, "Tracks as MOTChallenge rows", kFrame, kTarget, kFile);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override { out_.close(); }

 private:
  OutputFile out_;
};

// The annotations io.overlay_video and io.display draw: head circle, body box, direction arrow,
// prediction, the frame number, the controller's state and `extra` text.
void draw_overlay(cv::Mat& img, std::int64_t frame, const Target* t, const Prediction* p, const Command* c,
                  const std::string& extra = "");

// An annotated video: head circle, body box, direction arrow, prediction, state text.
// What an overlay draws from: the ports of io.overlay_video and io.display, declared once.
struct OverlayPorts {
  static constexpr Input<Frame> kFrame{"frame", "the camera frame"};
  static constexpr OptionalInput<Target> kTarget{"target", "the target to draw"};
  static constexpr OptionalInput<Prediction> kPrediction{"prediction", "the predictor's next position"};
  static constexpr OptionalInput<Command> kCommand{"command", "the controller's command (state text)"};
};

class OverlayVideo : public Node, public OverlayPorts {
 public:
  static constexpr Param<std::string> kFile{"file", "overlay.avi", "output video (relative to --out)"};
  static constexpr Param<std::string> kCodec{"codec", "MJPG", "FourCC", one_of("MJPG|FFV1|XVID|mp4v")};
  static constexpr Param<double> kFps{"fps", 30.0, "frame rate written in the file", range(1, 240)};
  static NodeSpec spec() {
    return skygraph::spec("io.overlay_video", Kind::sink, "Annotated video of the target, prediction and state", kFrame,
                          kTarget, kPrediction, kCommand, kFile, kCodec, kFps);
  }
  void open(const RunInfo& run) override { path_ = run.output_file(param(kFile)).string(); }
  void process(Context& ctx) override;
  void close() override { w_.release(); }

 private:
  cv::VideoWriter w_;
  std::string path_;
};

// A window with the overlay, for watching a run live (skygraph run --display adds one beside
// io.overlay_video). q or Esc, or closing the window, ends the run as Ctrl-C does. Needs a
// display: with none, the CLI refuses before running (OpenCV's GUI would abort the process).
class Display : public Node, public OverlayPorts {
 public:
  static constexpr Param<std::string> kTitle{"title", "skygraph", "window title"};
  static constexpr Param<double> kScale{"scale", 1.0, "window size / picture size", range(0.25, 4)};
  static NodeSpec spec() {
    NodeSpec s = skygraph::spec("io.display", Kind::sink, "A window with the overlay, fps and latency; q or Esc ends the run",
                                kFrame, kTarget, kPrediction, kCommand, kTitle, kScale);
    s.main_thread = true;  // OpenCV's Qt windows: Qt's timers work only on the main thread
    return s;
  }
  void process(Context& ctx) override;
  void close() override;

 private:
  bool open_ = false, quit_ = false;
  std::int64_t last_ns_ = 0;
  double fps_ = 0;
};

}  // namespace skygraph::io
