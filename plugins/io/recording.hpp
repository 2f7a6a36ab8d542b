#pragma once

#include <skygraph/skygraph.hpp>

#include <opencv2/videoio.hpp>

#include <map>

namespace skygraph::io {

// A recorded sequence played back like the simulator's camera: DIR/video.avi (or
// .mp4), DIR/truth.csv (the design's columns) and, if present, DIR/drone_truth.csv
// (altitude, heading; one row per picture: its frame number and time_s, so a stream with
// dropped pictures or an irregular rate plays with its own numbers and times). `skygraph sim
// render` writes exactly this; so can a labelled
// real flight. Same ports as sim.aerial_camera, so `--set camera.type=io.recording`
// scores any graph on it.
class RecordingSource : public Node {
 public:
  static constexpr Output<Frame> kFrame{"frame", "decoded BGR frame"};
  static constexpr Output<DroneState> kState{"state", "altitude and heading from drone_truth.csv (else `altitude`; none when unknown)"};
  static constexpr Output<GroundTruth> kTruth{"truth", "the rows of truth.csv for this frame"};
  static constexpr Param<std::string> kPath{"path", "", "folder with video.avi|video.mp4 and truth.csv", existing_path()};
  static constexpr Param<std::string> kAltitude{"altitude", "unknown",
                                                "altitude (m) when there is no drone_truth.csv; unknown: no state is emitted "
                                                "(a video carries no altitude: the chain measures its scale)",
                                                word_or_range("unknown", 0.3, 30)};
  static constexpr Param<double> kFps{"fps", 30.0, "frame rate for timestamps when the file has none", range(1, 1000)};
  static NodeSpec spec() {
    return skygraph::spec("io.recording", Kind::source, "Recorded video with its truth.csv, played like the simulator",
                          kFrame, kState, kTruth, kPath, kAltitude, kFps);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;

 private:
  cv::VideoCapture cap_;
  std::map<std::int64_t, GroundTruth> truth_;
  std::map<std::int64_t, DroneState> drone_;
  // drone_truth.csv's rows in order: the n-th picture's frame number and time. A stream with
  // dropped pictures numbers its frames with gaps (the simulator's world frames).
  std::vector<std::pair<std::int64_t, double>> rows_;
  double fps_ = 30;
  std::int64_t n_ = 0;
};

}  // namespace skygraph::io
