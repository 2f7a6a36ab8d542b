#pragma once

#include <skygraph/skygraph.hpp>

#include "snake.hpp"

namespace skygraph::vision {

// The study's clothes extraction: for the best head with clothes under it, a
// snake starts on a circle around the head and converges onto the body outline
// (edges of the clothes-likeness map); the hue histogram inside is the clothes
// model and the torso's minimum-area rectangle the body region. Runs to acquire
// the target (no model yet), not while tracking.
class AcmClothes : public Node {
 public:
  static constexpr Input<Frame> kFrame{"frame", "BGR image"};
  static constexpr Input<Circles> kHeads{"heads", "head candidates, best first"};
  static constexpr OptionalInput<Target> kLast{"last", "the final target of the previous tick (@-1)"};
  static constexpr OptionalInput<DroneState> kState{"state", "altitude for body size"};
  static constexpr Output<BodyRegion> kBody{"body", "clothes model (hue) and body region, when (re)acquired"};
  static constexpr Output<BodyRegion> kHead{"head", "head model (brightness) and head region, when (re)acquired"};
  static constexpr Param<double> kAlpha{"alpha", 0.6, "snake continuity weight", range(0, 10)};
  static constexpr Param<double> kBeta{"beta", 0.5, "snake curvature weight", range(0, 10)};
  static constexpr Param<double> kGamma{"gamma", 1.2, "snake image-energy weight", range(0, 10)};
  static constexpr Param<double> kStart{"start_radius", 0.42, "initial circle around the head (m)", range(0.1, 2)};
  static constexpr Param<int> kPoints{"points", 48, "snake points", range(8, 400)};
  static constexpr Param<double> kHueTol{"hue_tolerance", 7.0, "clothes hue band (OpenCV hue units)", range(1, 90)};
  // The ring crosses the shoulders in a thin band that shading and arms shift (tune
  // outdoors_3m_one_r6: ring 57, the shirt 49; 65 -> 90 % with shirt). Over the whole split it
  // did not pay: sim_tracking six-cell tracking mean, tune 83.4 -> 83.0 (outdoors several 73.9 ->
  // 68.6: same-clothes walkers swapped more), unseen 72.5 -> 74.5; a mean shift to the shirt's
  // hue mode within hue_tolerance, tune 82.9. Tune decides: ring by default.
  static constexpr Param<std::string> kModelHue{"model_hue", "ring",
                                                "the clothes model's hue: ring (the study's, the clothes hue in a ring round "
                                                "the head) or shirt (that hue re-centred on the extracted shirt's own pixels "
                                                "within twice hue_tolerance)",
                                                one_of("ring|shirt")};
  static constexpr Param<double> kMinClothes{"min_clothes", 0.35,
                                             "share of the ring around the head that is not floor to count as clothes, and "
                                             "the main hue's share of that (a pattern's other colours are the rest)",
                                             range(0, 1)};
  static constexpr Param<double> kFloorDistance{"floor_distance", 14,
                                                "a ring sample within this Lab distance of a floor sample (a ring 3.2 times "
                                                "further out) is floor, not clothes (0: every sample counts, as the study)",
                                                range(0, 100)};
  static constexpr Param<std::string> kAltitude{"altitude", "auto",
                                                "flight height (m) for body sizes when no state input, or auto: the scale is "
                                                "each head's image radius over head_radius (and over a drone state's altitude "
                                                "when the two disagree by more than scale_tolerance)",
                                                word_or_range("auto", 0.3, 30)};
  static constexpr Param<double> kHeadRadius{"head_radius", 0.105, "auto: a head's radius (m), the scale's yardstick", range(0.05, 0.3)};
  static constexpr Param<double> kScaleTol{"scale_tolerance", 0.2,
                                           "auto with a drone state: a head this much larger or smaller (relative) than the "
                                           "altitude implies sets the scale instead (a wrong altimeter)",
                                           range(0, 5)};
  static constexpr Param<double> kBodyWidth{"body_width", 0.5, "shoulder width with upper arms (m): the body box's size", range(0.1, 2)};
  static constexpr Param<double> kBodyDepth{"body_depth", 0.24, "chest depth (m)", range(0.05, 1)};
  static constexpr Param<bool> kDiscriminative{"discriminative", true,
                                               "weight the trackers' histograms by how unlike the surroundings each colour "
                                               "is (false: the plain histograms, as the study)"};
  static constexpr Param<double> kMaxReach{"max_reach", 0.35,
                                           "a head with more than this share of clothes on the snake's start circle is too "
                                           "small for the clothes around it (wrong scale): skipped",
                                           range(0, 1)};
  static constexpr Param<bool> kMeasureWidth{"measure_width", false,
                                             "the body model's size is the geometric mean of the camera model's and the "
                                             "outline's own span across the shoulders (2nd-98th percentile), when within 2x "
                                             "(off: on the tuning set a tie, 70.6 against 70.8 %, mean of six tracking cells; "
                                             "sleeves and patterns bias the span); false: the camera model's alone (the study)"};
  // A child's head is nearly an adult's: a box sized from the head (or the altitude) is an
  // adult's, and a child's 1.4 x box fails IoU wherever it is. The person's own width is
  // measured instead: both sides must agree (a shadow or a bag widens one, a sleeve of the
  // floor's colour shortens one), and the median of several frames re-sizes the model once.
  static constexpr Param<double> kSilhouette{"silhouette_size", 1,
                                             "share (in the log) of the body model's size taken from the person's own width "
                                             "across the shoulders, where the floor begins again (floor_distance; clothes of "
                                             "the model's hue always count): the median of 7 widths whose two sides agree, on "
                                             "the acquisition's picture and the next 60, where the final target was, re-sizes "
                                             "the model once (0: the camera model's size alone, as the study)",
                                             range(0, 1)};
  static constexpr Param<double> kSilhouetteGap{"silhouette_gap", 0.03,
                                                "silhouette_size: a run of floor this wide (m) across the band ends a side "
                                                "(a pattern's cell or a sleeve's seam shorter than that does not)",
                                                range(0, 0.2)};
  static constexpr Param<bool> kSilhouetteGrow{"silhouette_grow", false,
                                               "silhouette_size may also make the model larger than the box followed "
                                               "(false: only smaller; a box grown past the camera model's takes in a "
                                               "same-clothes walker crossing: sim_follow's crossing course, 10 seeds x 3 "
                                               "profiles, kept 20 of 30 episodes grown, 28 not, as many as before)"};
  static constexpr Param<bool> kWholeShirt{"whole_shirt", false,
                                           "the clothes model takes every colour inside the outline (stripes, checks, "
                                           "prints), not only the main hue (off: on the tuning set it lost more than it gained)"};
  static constexpr Param<std::string> kPick{"pick", "center", "several heads with clothes: the one nearest the image centre (the drone starts over its target) or the best-scoring", one_of("center|best")};
  static constexpr Param<int> kReacquire{"reacquire_after", 0, "also re-acquire after this many lost frames (0: only once)", at_least(0)};
  static constexpr Param<int> kCentreRetries{"centre_retries", 5,
                                             "pick center: frames the centre head with clothes under it is retried when its "
                                             "outline does not converge, before a head further out is taken",
                                             at_least(0)};
  // The drone starts over its target: a head near the middle is more likely the target than
  // its test is to be right. A child's narrow torso, a shirt mostly of white checks or stripes
  // put less than min_clothes of the ring on one trusted hue; taking someone further out then
  // loses the whole run.
  static constexpr Param<double> kCentreZone{"centre_zone", 0.25,
                                             "pick center: a head within this share of the picture's short side from its "
                                             "middle is the one the drone started over: it is retried when its ring test "
                                             "fails too, centre_retries frames, then as many more with a looser ring (3/4 of "
                                             "min_clothes, the main hue's share counted among the trusted hues) before a "
                                             "head further out is taken; before the first acquisition a frame with no head "
                                             "there counts as such a miss too (0: as any head)",
                                             range(0, 1)};
  static constexpr Param<bool> kInnerRing{"inner_ring", true,
                                          "when the ring a hand beyond the head finds no clothes, try one just outside the "
                                          "hair (a narrow torso with bare arms, a dark shirt beside a shadow); a head of the "
                                          "clothes' own colour is then refused"};
  static NodeSpec spec() {
    return skygraph::spec("vision.acm_clothes", Kind::detector, "Active-contour clothes extraction around the head",
                          kFrame, kHeads, kLast, kState, kBody, kHead, kAlpha, kBeta, kGamma, kStart, kPoints, kHueTol, kModelHue,
                          kMinClothes, kFloorDistance, kAltitude, kHeadRadius, kScaleTol, kBodyWidth, kBodyDepth, kDiscriminative, kWholeShirt, kMaxReach, kPick, kReacquire, kCentreRetries, kCentreZone, kInnerRing,
                          kMeasureWidth, kSilhouette, kSilhouetteGap, kSilhouetteGrow);
  }
  void process(Context& ctx) override;

 private:
  double px_per_m_at(const Circle& head, const DroneState* st, int image_width) const;
  // The ring round a head where the clothes are looked for, and whose 3.2x is the floor's.
  static double ring_px(const Circle& head, double ppm);
  // One silhouette_span measure, kept when within kMinWidth..kMaxWidth of box_px.
  void add_width(const cv::Mat& hsv, const cv::RotatedRect& torso, const Circle& head, double hue, double ppm, double box_px,
                 double aspect);
  void refine_size(Context& ctx, const Target* last);
  static constexpr int kMeasures = 7, kMeasureFrames = 60;
  BodyRegion model_;            // silhouette_size: the model emitted, and the widths measured since
  std::vector<double> widths_;  // the person's width over the body box's
  int measure_left_ = 0;        // frames left to measure in
  cv::Mat prev_;                // the previous picture, while measuring
  bool acquired_ = false;
  double model_aspect_ = 1;  // the pixel aspect the model was taken with
  int centre_misses_ = 0;
};

// The pieces, for tests and for the redetector.
struct ClothesFit {
  std::vector<cv::Point2f> contour;
  cv::RotatedRect torso;
  cv::Mat mask;  // clothes pixels (full image size)
  double hue = 0;
};
// What counts as clothes on the ring around a head.
struct RingTest {
  double min_share = 0.35;     // not-floor share of the ring, and the main hue's share of that
  double tol = 7;              // hue band
  double floor_distance = 0;   // Lab distance to a sample of the floor further out that is floor (0: no floor test)
  double aspect = 1;           // the picture's pixel aspect: the ring is a ground circle
  bool hues_apart = false;     // a ring sample whose trusted hue is > tol from a floor sample's is not like it
  bool share_of_trusted = false;  // the main hue's share of the samples whose hue can be trusted (not of all clothes)
};
// Dominant clothes hue on a ring around the head, or <0 when there are no clothes there.
double clothes_hue_around(const cv::Mat& hsv, const Circle& head, double ring_px, const RingTest& test);
// `aspect`: the picture's pixel aspect (packets.hpp); the snake starts on a ground circle.
ClothesFit fit_clothes(const cv::Mat& hsv, const Circle& head, double hue, double hue_tol,
                       double start_radius_px, double torso_px, int points, const SnakeParams& sp, double aspect = 1);
// `mask` without the pixels within floor_distance (Lab) of a floor sample on the ring 3.2 x
// ring_px round the head (the floor, learned on the spot as clothes_hue_around does).
cv::Mat unlike_floor(const cv::Mat& hsv, const cv::Mat& mask, const Circle& head, double ring_px, double floor_distance,
                     double aspect = 1);
// Share of the points on a circle whose hue is within tol of `hue` (and trustworthy).
double hue_share_on_circle(const cv::Mat& hsv, cv::Point2f centre, double radius, double hue, double tol, double aspect = 1);
// Torso only: clothes pixels opened with a disc that removes arms.
cv::RotatedRect torso_box(const cv::Mat& clothes_mask, double torso_px);
// The clothes' span along the torso's long side, on the ground (square pixels): the 2nd to the
// 98th percentile of the pixels' positions, sleeves included. <0: too few pixels.
double shoulder_span(const cv::Mat& clothes_mask, const cv::RotatedRect& torso, double aspect = 1);
// The person's width across the torso's long side, on the ground (square pixels), through
// the head's place across it: on each side, out to where a band `band_px` either side of the
// shoulder line is mostly floor again (within floor_distance, Lab, of a sample on the ring
// 3.2 x ring_px round the head; pixels of `hue` within tol are never floor). <0 when the two
// sides differ by more than a quarter (a shadow, a bag, a sleeve like the floor), or when
// reach_px on a side is not enough to find the floor.
double silhouette_span(const cv::Mat& hsv, const cv::RotatedRect& torso, const Circle& head, double hue, double tol, double ring_px,
                       double band_px, double reach_px, double floor_distance, double aspect = 1, double gap_px = 2);

}  // namespace skygraph::vision
