#pragma once

#include <skygraph/skygraph.hpp>

namespace skygraph::vision {

// The chain's thresholds (Canny, votes, window sizes in pixels, blur kernels) were set on
// 640-wide pictures; a 320x240 or 1280x720 video puts the same person at half or twice the
// pixels, and the same thresholds then mean other things (tune split, tracking by format:
// 640x480 92.5 %, 1280x720 79.9 %, 320x240 63.1 %). So the chain works on the picture scaled
// to one width, and vision.to_picture takes what it found back to the picture's pixels.
// Shrunk, the 13 tune 1280x720 scenes tracked 84.0 % (and cost a quarter); enlarged, the ten
// 320x240 ones 57.8 %: interpolation adds no edges, only softens them. So by default only
// wider pictures are scaled.
//
//   work:    { type: vision.working_size, inputs: { frame: in.frame } }
//   heads:   { type: vision.hough_head, inputs: { frame: work.frame, ... } }
//   picture: { type: vision.to_picture, inputs: { picture: in.frame, work: work.frame, target: kalman.target } }
//
// The scale is the same along x and y: a stretched 4:3 stream stays stretched (the chain
// measures its pixel aspect itself). A picture already that wide is forwarded, not copied.
class WorkingSize : public Node {
 public:
  static constexpr Input<Frame> kFrame{"frame", "the camera picture"};
  static constexpr Output<Frame> kOut{"frame", "the picture scaled to `width` (same index and time)"};
  static constexpr Param<int> kWidth{"width", 640, "width the chain works at, px (0: the picture's own)", range(0, 8192)};
  static constexpr Param<bool> kEnlarge{"enlarge", false, "a narrower picture is enlarged to `width` too (false: kept)"};
  static NodeSpec spec() {
    return skygraph::spec("vision.working_size", Kind::utility, "The picture scaled to the width the chain works at", kFrame,
                          kOut, kWidth, kEnlarge);
  }
  void process(Context& ctx) override;
};

// What a chain found on its working picture, in the camera picture's pixels again: positions,
// radii, boxes, contours and velocities times picture width / working width. Every input is
// optional; each one present this tick comes out under the same name.
class ToPicture : public Node {
 public:
  static constexpr Input<Frame> kPicture{"picture", "the camera picture (its size is the answer's)"};
  static constexpr Input<Frame> kWork{"work", "the picture the chain worked on (vision.working_size)"};
  static constexpr OptionalInput<Target> kTargetIn{"target", "final target"};
  static constexpr OptionalInput<Prediction> kPredictionIn{"prediction", "prediction"};
  static constexpr OptionalInput<Circles> kHeadsIn{"heads", "head candidates"};
  static constexpr OptionalInput<BodyRegion> kClothesIn{"clothes", "clothes model"};
  static constexpr OptionalInput<BodyRegion> kHeadTrackIn{"head_track", "head tracker's region"};
  static constexpr OptionalInput<BodyRegion> kBodyTrackIn{"body_track", "body tracker's region"};
  static constexpr OptionalInput<Target> kExistIn{"exist", "existence's target"};
  static constexpr OptionalInput<Target> kPersonIn{"person", "labelling's target"};
  static constexpr OptionalInput<Target> kRedetectIn{"redetect", "redetection's target"};
  static constexpr Output<Target> kTarget{"target", "final target, picture pixels"};
  static constexpr Output<Prediction> kPrediction{"prediction", "prediction, picture pixels"};
  static constexpr Output<Circles> kHeads{"heads", "head candidates, picture pixels"};
  static constexpr Output<BodyRegion> kClothes{"clothes", "clothes model, picture pixels"};
  static constexpr Output<BodyRegion> kHeadTrack{"head_track", "head tracker's region, picture pixels"};
  static constexpr Output<BodyRegion> kBodyTrack{"body_track", "body tracker's region, picture pixels"};
  static constexpr Output<Target> kExist{"exist", "existence's target, picture pixels"};
  static constexpr Output<Target> kPerson{"person", "labelling's target, picture pixels"};
  static constexpr Output<Target> kRedetect{"redetect", "redetection's target, picture pixels"};
  static NodeSpec spec() {
    return skygraph::spec("vision.to_picture", Kind::utility, "A chain's answers from its working picture back to the camera's",
                          kPicture, kWork, kTargetIn, kPredictionIn, kHeadsIn, kClothesIn, kHeadTrackIn, kBodyTrackIn, kExistIn,
                          kPersonIn, kRedetectIn, kTarget, kPrediction, kHeads, kClothes, kHeadTrack, kBodyTrack, kExist, kPerson,
                          kRedetect);
  }
  void process(Context& ctx) override;
};

}  // namespace skygraph::vision
