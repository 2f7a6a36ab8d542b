// The tracker contract: what makes a tracker drop into the study's chain in place of Mean
// Shift (`--set body.type=my.tracker`, nothing else changed). Its ports and shared params are
// declared once here; a tracker author subclasses BoxTracker and writes start and step:
//
//   #include <skygraph/contracts/tracker.hpp>
//   class MedianFlow : public sg::BoxTracker {
//    public:
//     static sg::NodeSpec spec() { return tracker_spec("example.median_flow", "what it does", kPoints); }
//    protected:
//     void start(const cv::Mat& bgr, const cv::Rect& box) override { ... }          // (re)start on box
//     bool step(const cv::Mat& bgr, cv::Rect& box) override { ...; return found; }  // follow into this frame
//   };
//   SKYGRAPH_PLUGIN(MedianFlow)
//
// BoxTracker does the rest the chain relies on: taking a new model from `init`, following the
// person's image size (`scale`, else the altitude in `state`), re-centring on the chain's final
// target (`recenter`, @-1) and restarting there, snapping a head tracker to a detected circle
// (`detections`), and reporting the region even when lost (vision.existence decides).
// A node with its own process (vision.meanshift) takes the ports from TrackerPorts and lists
// kTrackerContract in its spec; the loader checks that a claim keeps every port.
#pragma once

#include <opencv2/core.hpp>

#include "skygraph/skygraph.hpp"

namespace skygraph {

// A head tracker's answer checked against the head detector of the same frame: the circle
// nearest `centre` within snap x radius, or nullptr. Trackers of heads follow colour and
// drift on hair like the shirt; the detector measures the head itself.
// `start`: where the tracker began this frame (the last answer); a circle further than one
// radius from it is a jump to someone else's head (a look-alike crossing), not a correction.
// Only circles scoring at least min_score (a head-model likeness) count.
const Circle* head_detection_near(const Circles* detections, cv::Point2f centre, float radius, double snap, cv::Point2f start,
                                  double min_score);

// The head snap every head tracker shares (the same ports and params, so a swap keeps the wiring).
struct HeadSnap {
  static constexpr OptionalInput<Circles> kDetections{"detections", "head candidates of this frame (vision.hough_head): the head snaps to one on it"};
  // 0.6 -> 1.5 on the tuning set: tracking 54 -> 57 %, direction 42 -> 45 % (mean of six cells;
  // 3 scored the same). A colour tracker that jumped to a hand is more than 0.6 radii off.
  // 1.5 -> 3 (tune/, 72 sequences): six-cell mean 88.6 -> 89.3, lost first at the head tracker
  // 4.3 -> 3.5 %; unseen/ 76.7 -> 77.6. A head whose cap or hair has the shirt's brightness slides
  // 1.5-2 radii onto the shirt beside a circle the detector still finds; the start condition (one
  // radius from where the head was) keeps it off other heads.
  static constexpr Param<double> kSnap{"snap", 3.0,
                                       "head: a detected circle within this x the head's radius of the tracked centre (and "
                                       "within one radius of where the head was) is the head's position (its colour model "
                                       "alone drifts on hair like the shirt); 0: never",
                                       range(0, 6)};
  static constexpr Param<double> kSnapScore{"snap_score", 0.0,
                                            "head: only a circle this like the head model is snapped to (hough_head's "
                                            "score; auto: a round patch alone scores at most 0.71 once the head is learned; "
                                            "0.75 measured worse on the tuning set)",
                                            range(0, 1)};
};

// The size a tracker's region should have now, which every tracker shares. Trackers keep the
// size of the model they were given; the person's image size changes as the drone climbs or
// descends. The size follows a measurement: a reference region's size change since the model
// (the head tracker's, for the body), else the altitude's (image size ~ 1 / altitude).
struct SizeFollow {
  static constexpr OptionalInput<BodyRegion> kScale{"scale", "a region whose size change since the model scales this one (the head tracker's region)"};
  static constexpr OptionalInput<DroneState> kState{"state", "altitude: without `scale`, the size follows its change since the model"};
  static constexpr Param<double> kRescale{"rescale", 0.2, "how fast the size follows its measurement, per frame (0: the model's fixed size, as the study)", range(0, 1)};
  // A new model: sizes are relative to it from the next measurement on.
  void restart_size() { size_scale = 1, ref_size = 0, ref_alt = 0; }
  // Moves size_scale towards the measured scale by `rate`; returns it.
  double follow_size(const BodyRegion* ref, const DroneState* state, double rate);
  // Moves size_scale towards `want` (the size measured some other way / the model's) by `rate`.
  double follow_size(double want, double rate);
  double size_scale = 1;  // the size now / the model's
  double ref_size = 0, ref_alt = 0;
};

// The contract's ports and shared params.
struct TrackerPorts : HeadSnap, SizeFollow {
  static constexpr Input<Frame> kFrame{"frame", "BGR image"};
  static constexpr OptionalInput<BodyRegion> kInit{"init", "a new model and window (from vision.acm_clothes)"};
  static constexpr OptionalInput<Target> kRecenter{"recenter", "the final target of the previous tick (@-1)"};
  static constexpr Output<BodyRegion> kRegion{"region", "tracked region with its model"};
  static constexpr Param<std::string> kPart{"part", "body", "which part of a Target re-centres this tracker", one_of("body|head")};
  static constexpr Param<int> kRecenterMax{"recenter_max_missing", 45, "follow the target's prediction for at most this many lost frames", at_least(0)};
};

inline constexpr const InputDecl* kTrackerInputs[] = {&TrackerPorts::kFrame,      &TrackerPorts::kInit,
                                                      &TrackerPorts::kRecenter,   &TrackerPorts::kDetections,
                                                      &TrackerPorts::kScale,      &TrackerPorts::kState};
inline constexpr const OutputDecl* kTrackerOutputs[] = {&TrackerPorts::kRegion};
inline constexpr ContractDecl kTrackerContract{"tracker", "skygraph/contracts/tracker.hpp", kTrackerInputs, 6, kTrackerOutputs, 1};

class BoxTracker : public Node, public TrackerPorts {
 public:
  static constexpr Param<double> kRestart{"restart", 0.25,
                                          "re-centred further than this x region size from the tracker: restart it there",
                                          range(0, 10)};

  void process(Context& ctx) final;

 protected:
  // The contract's ports and params first, then the method's own.
  template <class... Own>
  static NodeSpec tracker_spec(const char* type, const char* doc, const Own&... own) {
    return skygraph::spec(type, Kind::tracker, doc, kTrackerContract, kFrame, kInit, kRecenter, kDetections, kScale, kState,
                          kRegion, kPart, kRecenterMax, kRestart, kSnap, kSnapScore, kRescale, own...);
  }
  // (Re)start on `box` (inside the image); `model_` holds the colour model.
  virtual void start(const cv::Mat& bgr, const cv::Rect& box) = 0;
  // Follow into this frame: move `box`; false when the method lost the target.
  virtual bool step(const cv::Mat& bgr, cv::Rect& box) = 0;
  // The rotated box to report; by default the tracked window with the model's size.
  virtual cv::RotatedRect report(const cv::Rect& box) const;

  BodyRegion model_;

 private:
  cv::Rect box_;
  cv::Size2f model_size_;
  double started_scale_ = 1;  // the size scale the method was last (re)started at
  bool started_ = false;
};

}  // namespace skygraph
