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
//
// Diagnosis (diagnosis.csv, one row per frame with the target visible): which stage of the
// chain still had the target, from the optional stage inputs that are connected (empty
// column: not connected), and `lost_at`, the first stage that lost it on a frame the final
// answer failed. Until a clothes model from the right person exists the loss is `head` (no
// head candidate on the target) or `clothes`; after that the first of head_tracker,
// body_tracker, existence, labelling, redetection (each: the right person's head), `final`
// (the stages after redetection: direction, Kalman) that failed, else `body_box`: the final
// answer is the right person, its body box overlaps theirs less than `iou`. On frames with
// the right person also `body_scale` (the box's size against theirs) and `size_alone` (1: lost
// at body_box, and their own size at the box's place and angle would have passed): whether the
// boxes to work on are mis-sized or misplaced.
class TruthEval : public Node {
 public:
  static constexpr OptionalInput<Target> kTarget{"target", "the chain's answer"};
  static constexpr Input<GroundTruth> kTruth{"truth", "ground truth of the frame"};
  // Diagnosis: the chain's stages, each optional.
  static constexpr OptionalInput<Circles> kHeads{"heads", "diagnosis: head candidates (one within the true radius: the head stage has it)"};
  static constexpr OptionalInput<BodyRegion> kClothes{"clothes", "diagnosis: the clothes model when (re)acquired (from the right person?)"};
  static constexpr OptionalInput<BodyRegion> kHeadTrack{"head_track", "diagnosis: the head tracker's region (centre on the true head?)"};
  static constexpr OptionalInput<BodyRegion> kBodyTrack{"body_track", "diagnosis: the body tracker's region (centre on the true body?)"};
  static constexpr OptionalInput<Target> kExist{"exist", "diagnosis: existence judgement (said present?)"};
  static constexpr OptionalInput<Target> kPerson{"person", "diagnosis: labelling's target (the right person, tracked?)"};
  static constexpr OptionalInput<Target> kRedetect{"redetect", "diagnosis: after redetection (the right person, tracked?)"};
  static constexpr Param<std::string> kFile{"file", "metrics.json", "metrics (relative to --out)"};
  static constexpr Param<std::string> kTable{"table", "metrics.md", "Markdown table (relative to --out)"};
  static constexpr Param<std::string> kLabel{"label", "", "row label (e.g. the scenario)"};
  static constexpr Param<double> kTolerance{"direction_tolerance", 10.0, "direction success tolerance (deg)", range(0, 180)};
  static constexpr Param<double> kIou{"iou", 0.5, "body IoU for tracking success", range(0, 1)};
  static constexpr Param<std::string> kDiagnosis{"diagnosis", "diagnosis.csv", "per-frame stage diagnosis (relative to --out; empty: none)"};
  static constexpr Param<int> kEpisodeTail{"episode_tail", 30, "closed loop: the last frames that must show the target tracked", range(1, 100000)};
  static NodeSpec spec() {
    return skygraph::spec("eval.truth", Kind::sink, "Success rates against ground truth (the design's protocol)", kTarget,
                          kTruth, kHeads, kClothes, kHeadTrack, kBodyTrack, kExist, kPerson, kRedetect, kFile, kTable,
                          kDiagnosis, kLabel, kTolerance, kIou, kEpisodeTail);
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
  void diagnose(Context& ctx, const GroundTruth& gt, const PersonTruth& truth, const Target* final);
  OutputFile diag_;
  int model_right_ = -1;  // the clothes model: -1 none yet, 0 from someone else, 1 from the target
  RunInfo run_;
  bool open_ = false;
};

double iou(const cv::Rect2f& a, const cv::Rect2f& b);
// diagnosis.csv's body_scale: a box's linear size against the true body's (sqrt of the areas' ratio).
double body_scale(const cv::RotatedRect& box, const cv::RotatedRect& truth);
// Its size_alone: the true box, at `box`'s centre and long-side angle, has IoU >= min_iou.
bool size_alone(const cv::RotatedRect& box, const cv::RotatedRect& truth, double min_iou);

// The diagnosis stages in chain order, as diagnosis.csv's columns (between frame and lost_at) and
// lost_at's values. After lost_at: body_scale and size_alone, on frames with the right person.
inline const std::vector<std::string>& diagnosis_stages() {
  static const std::vector<std::string> s = {"head",      "clothes",     "head_tracker", "body_tracker", "existence",
                                             "labelling", "redetection", "final",        "body_box"};
  return s;
}

}  // namespace skygraph::eval
