#pragma once

#include <skygraph/skygraph.hpp>

#include <map>

namespace skygraph::eval {

// Scores targets against ground truth with the design's protocol:
//   counted frame: the target is visible;
//   head success: detected head centre within the true head radius;
//   tracking success: head success and IoU >= 0.5 of the body boxes (axis-aligned
//     boxes of the rotated rectangles), which also means the right person;
//   direction success: wrapped |theta - theta_true| < tolerance on frames where the target
//     moves, measured on the right person (head success).
// Closed-loop episode (design): success when the run ends with the drone in the air and
// the target in view and tracked over most of the last episode_tail frames (kept in view
// to the goal, or lost, re-found after rising and followed to the goal).
// Writes metrics.json and a Markdown table in the shape of the study's at close.
class TruthEval : public Node {
 public:
  static constexpr OptionalInput<Target> kTarget{"target", "the chain's answer"};
  static constexpr Input<GroundTruth> kTruth{"truth", "ground truth of the frame"};
  static constexpr Param<std::string> kFile{"file", "metrics.json", "metrics (relative to --out)"};
  static constexpr Param<std::string> kTable{"table", "metrics.md", "Markdown table (relative to --out)"};
  static constexpr Param<std::string> kLabel{"label", "", "row label (e.g. the scenario)"};
  static constexpr Param<double> kTolerance{"direction_tolerance", 10.0, "direction success tolerance (deg)", range(0, 180)};
  static constexpr Param<double> kIou{"iou", 0.5, "body IoU for tracking success", range(0, 1)};
  static constexpr Param<int> kEpisodeTail{"episode_tail", 30, "closed loop: the last frames that must show the target tracked", range(1, 100000)};
  static NodeSpec spec() {
    return skygraph::spec("eval.truth", Kind::sink, "Success rates against ground truth (the design's protocol)", kTarget,
                          kTruth, kFile, kTable, kLabel, kTolerance, kIou, kEpisodeTail);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override;

  struct Counts {
    std::int64_t frames = 0, head = 0, tracking = 0, moving = 0, direction = 0, reported = 0;
  };
  const Counts& counts() const { return c_; }

 private:
  Counts c_;
  // Closed-loop episode: per frame, was the target in view and tracked, and was the drone up.
  struct Tick {
    bool visible, tracked, airborne;
  };
  std::vector<Tick> ticks_;
  RunInfo run_;
  bool open_ = false;
};

double iou(const cv::Rect2f& a, const cv::Rect2f& b);

}  // namespace skygraph::eval
