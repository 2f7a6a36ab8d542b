#pragma once

#include <skygraph/skygraph.hpp>

#include <array>

namespace skygraph::vision {

// The study's head detector: Hough circles in the radius range the altitude
// implies, each scored by how much its brightness histogram looks like the head
// model (black hair by default, or a learned cap). Full frame until there is a
// prediction, then a search region around it.
//
// altitude: auto (the default) measures the scale from the video: until a person is
// confirmed (the final target, `target@-1`, present with a head) heads are searched
// over the radii seen from auto_min..auto_max metres (a drone state's altitude narrows
// that for the first seed_frames frames, so a wrong altimeter cannot blind it); then the
// range is locked on the confirmed head's radius, which follows the circles found on
// the target (a drone climbing or a person seen larger) and, with a drone state, the
// altitude's ratio since the lock. Lost for relock_after frames: the wide search again.
class LabRegion;  // hough_head.cpp: the frame in Lab, converted once per tick

class HoughHeadDetector : public Node {
 public:
  static constexpr Input<Frame> kFrame{"frame", "BGR image"};
  static constexpr OptionalInput<DroneState> kState{"state", "altitude for the radius range"};
  static constexpr OptionalInput<Prediction> kAround{"around", "search near this position (e.g. predict.kalman@-1)"};
  static constexpr OptionalInput<Frame> kPicture{"picture",
                                                "the camera's picture before vision.working_size: its size says whether it "
                                                "can be the AR.Drone 2's stretched stream (pixel_aspect auto)"};
  static constexpr Output<Circles> kHeads{"heads", "candidates, best first (score = similarity to the head model)"};
  static constexpr Param<double> kHeadRadius{"head_radius", 0.105, "head radius (m)", range(0.05, 0.3)};
  static constexpr Param<double> kMargin{"margin", 0.25, "radius range = head_radius * (1 -/+ margin)", range(0, 0.9)};
  static constexpr OptionalInput<Target> kTarget{"target", "the final target of the previous tick (@-1): locks the scale (altitude auto)"};
  static constexpr Param<std::string> kAltitude{"altitude", "auto",
                                                "flight height (m) for the radius range when no state input, or auto: "
                                                "measured from the heads of the video",
                                                word_or_range("auto", 0.3, 30)};
  static constexpr Param<double> kAutoMin{"auto_min", 1.5, "auto: lowest flight height searched (m)", range(0.3, 30)};
  static constexpr Param<double> kAutoMax{"auto_max", 8.0, "auto: highest flight height searched (m)", range(0.3, 60)};
  static constexpr Param<int> kSeedFrames{"seed_frames", 30,
                                          "auto with a drone state: frames its altitude alone sets the range before the wide search",
                                          at_least(0)};
  static constexpr Param<int> kRelock{"relock_after", 90, "auto: frames without the target before the scale is searched again",
                                      at_least(1)};
  static constexpr Param<double> kCanny{"canny", 90.0, "Canny high threshold for the edge image", range(1, 500)};
  static constexpr Param<double> kVotes{"votes", 14.0, "accumulator threshold", range(1, 500)};
  static constexpr Param<double> kMinScore{"min_score", 0.6, "drop candidates less similar than this", range(0, 1)};
  static constexpr Param<double> kSearch{"search", 1.5, "search region half-size in head radii x 4 around a prediction", range(0.5, 20)};
  static constexpr Param<std::string> kModel{"model", "auto",
                                             "head model: auto (a round patch of one colour unlike its surroundings, then "
                                             "the confirmed target's own head colour), black (hair, as the study), or a "
                                             "cap YAML from skygraph learn-cap"};
  // HOUGH_GRADIENT_ALT (OpenCV 4.3+), a second detector to compare with: sub-pixel
  // edges, and a circle-perfectness threshold in place of the accumulator count.
  static constexpr Param<std::string> kMethod{"method", "gradient", "Hough variant", one_of("gradient|gradient_alt")};
  static constexpr Param<double> kPerfectness{"perfectness", 0.7, "gradient_alt: how round a circle must be", range(0.01, 1)};
  // A blond head on a yellow shirt, a red cap on a green one: as bright as what is under
  // them, so grey has no edge there; their colours differ.
  static constexpr Param<std::string> kEdges{"edges", "lab",
                                             "images the circles are sought in: grey (the study) or lab (grey and Lab's "
                                             "two colour axes, the circles of all three; while tracking the one that "
                                             "sees the target's head)",
                                             one_of("grey|lab")};
  // A search of the whole frame in three planes is the chain's dearest frame (640x480, the
  // locked head lost: 19-22 ms in the realtime loop beside a simulator): there a frame's cost is
  // the command's latency, so the planes can take turns while the target is not seen.
  static constexpr Param<std::string> kLostPlanes{"lost_planes", "all",
                                                  "edges lab, the target not seen (searching anyone, or its lost head): "
                                                  "every plane every frame, or turn: one plane a frame in turn (a third "
                                                  "of the cost; a head only one plane sees is found up to two frames later)",
                                                  one_of("all|turn")};
  // The same frame's other half: a locked head of 16-28 px sought over the whole picture at full
  // size. Shrunk until the head is 10 px, a lost head costs a third again; near the prediction
  // (the target seen) nothing changes. The standard realtime graphs set 10; offline it costs
  // (tune split, tracking mean 83.4 -> 81.9 %: a shrunk lost head is found less surely).
  static constexpr Param<int> kLostLevelRadius{"lost_level_radius", 0,
                                               "scale locked, the target not seen (the whole picture searched): circles "
                                               "larger than this (px) are sought on the picture shrunk until they are "
                                               "this large (0: never shrunk)",
                                               range(0, 64)};
  static constexpr Param<std::string> kLearnOn{"learn_on", "circle",
                                               "model auto: the target's head colour is learned from the circle found on "
                                               "its head this frame (circle), or at the final target's head wherever it "
                                               "is (target: also where a tracker only guessed it)",
                                               one_of("circle|target")};
  static constexpr Param<int> kMax{"max", 8, "at most this many candidates", range(1, 100)};
  // A 7 px head (320x240 from 4 m) has too few edge pixels for the votes once the picture is
  // blurred; enlarged, the same head is found. Only with the scale known (a range within an
  // octave): a wide search enlarged found circles inside heads (tune simple_4m_one_r3 76 -> 21 %).
  // And only where the whole picture is searched (acquiring at the altitude's scale, or lost):
  // near a prediction the enlarged search cost more than it found (tune six-cell mean 83.9 ->
  // 83.7 %). Whole picture only, with learn_on circle: 83.9 -> 86.2 % (cluttered_4m_several_r1
  // 8.5 -> 79.8 %, _r6 19.3 -> 99.5 %: their 7 px heads acquired at all).
  static constexpr Param<int> kMinLevelRadius{"min_level_radius", 10,
                                              "scale known and the whole picture searched (acquiring, or the target lost): "
                                              "circles smaller than this (px) are sought on the picture enlarged until "
                                              "they are this large (0: never enlarged)",
                                              range(0, 64)};
  static constexpr Param<std::string> kAspect{"pixel_aspect", "auto",
                                              "pixel height / width: 1 square, 0.75 a 4:3 camera stretched into 16:9 "
                                              "(the AR.Drone 2 bottom stream), auto: on a 16:9 picture of at most 640x360 (the "
                                              "camera's, `picture`, else `frame`) both tried until a person is confirmed, then "
                                              "measured on that person's head (aspect_frames), square otherwise",
                                              word_or_range("auto", 0.3, 3)};
  static constexpr Param<int> kAspectFrames{"aspect_frames", 20,
                                            "auto pixel_aspect: frames of the confirmed head's outline that decide it (the "
                                            "geometric mean of its height / width: under 0.87 stretched, else square)",
                                            range(1, 1000)};
  static NodeSpec spec() {
    return skygraph::spec("vision.hough_head", Kind::detector, "Hough-circle heads scored against a head colour model",
                          kFrame, kState, kAround, kTarget, kPicture, kHeads, kHeadRadius, kMargin, kAltitude, kAutoMin, kAutoMax,
                          kSeedFrames, kRelock, kCanny, kVotes, kMinScore, kSearch, kModel, kLearnOn, kMethod, kPerfectness, kEdges, kLostPlanes, kMax, kMinLevelRadius, kLostLevelRadius, kAspect,
                          kAspectFrames);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;

 private:
  // The radius range [lo, hi] in px for this frame (and, auto, the scale bookkeeping).
  std::pair<double, double> radius_range(const DroneState* st, const Target* target, int image_width);
  double pixel_aspect(const Target* target);  // camera_ set first
  // auto: the confirmed head's outline, frame by frame, until aspect_frames decide the aspect.
  void measure_aspect(const LabRegion& bgr, const Target* target, const std::vector<cv::Vec3f>& found, cv::Point2f offset);
  std::array<bool, 3> planes_to_search(bool tracking);  // grey, a, b
  void follow_scale(const Target* target, const std::vector<cv::Vec3f>& found, cv::Point2f offset);

  double auto_score(const LabRegion& bgr, const Circle& c) const;
  void learn(const LabRegion& bgr, const Target* target, const std::vector<cv::Vec3f>& found, cv::Point2f offset);

  cv::Mat model_;  // value histogram (black) or hue histogram (cap)
  int channel_ = 2;  // -1: model auto
  bool learned_ = false;     // auto: the target's head colour is known
  cv::Vec3d head_lab_;       // its mean (8-bit Lab) and spread
  double head_spread_ = 0;
  double locked_r_ = 0;    // auto: the confirmed person's head radius (px); 0 = searching
  double locked_alt_ = 0;  // the drone's altitude when it was locked (0: no state)
  double ratio_ = 1;       // locked_alt_ / the altitude now: what the locked radius is scaled by
  int unconfirmed_ = 0;    // frames searched without a confirmed person
  int lost_ = 0;           // frames since the locked target was last present
  double aspect_ = 1, last_aspect_ = 1;  // pixel aspect in use, and the one of the last frame
  bool aspect_locked_ = false;
  int aspect_turn_ = 0;
  std::string name_;           // the node's, for the one line that says which aspect was measured
  cv::Size camera_;            // the camera's picture size (`picture`, else the frame's)
  bool aspect_said_ = false;   // an HD 16:9 camera's square pixels were said
  std::vector<double> aspect_seen_;  // auto: the head outlines measured so far (height / width)
  int aspect_samples_ = 0;           // and how many; at aspect_frames the aspect is decided
  // edges lab: how often each plane (grey, a, b) put a circle on the tracked head lately;
  // while tracking only the best is searched (an untried plane keeps 1).
  std::array<double, 3> plane_hits_{1, 1, 1};
  int lost_turn_ = 0;  // lost_planes turn: which plane is searched next
};

}  // namespace skygraph::vision
