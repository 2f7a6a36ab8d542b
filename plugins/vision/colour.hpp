// Colour work shared by the vision nodes: HSV in a window, masks where hue is
// meaningful, 1-D histograms and back-projection, circular hue distance.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>

#include <skygraph/contracts/tracker.hpp>
#include <skygraph/packets.hpp>
#include <skygraph/pixel_aspect.hpp>
#include <skygraph/spec.hpp>

namespace skygraph::vision {

constexpr int kHueBins = 30, kValueBins = 32;

// A window clipped to the image (may be empty).
cv::Rect clip(const cv::Rect& r, const cv::Size& s);
cv::Rect around(cv::Point2f c, float half_w, float half_h, const cv::Size& s);

// A hue is trustworthy on a pixel coloured enough: grey, white, black and deep shadow carry
// none (their hue is noise). What makes a hue noise is a small chroma (max - min of B, G, R,
// that is S x V / 255), not darkness itself: a dark but deeply coloured shirt keeps its hue.
// S x V >= 3000 is chroma 11.8, the old rule's corner (S 60 at V 50); the old rule also refused
// every pixel under V 50 (tune six-cell mean 70.8 -> 74.7 %). One rule for every mask, ring and count.
constexpr int kTrustS = 60, kTrustSV = 3000;
inline bool hue_trusted(const cv::Vec3b& hsv) { return hsv[1] >= kTrustS && int(hsv[1]) * hsv[2] >= kTrustSV; }
// Pixels whose hue is trustworthy.
cv::Mat hue_mask(const cv::Mat& hsv);

// Histogram over one HSV channel of `hsv` under `mask`, normalised to max 255.
cv::Mat histogram(const cv::Mat& hsv, const cv::Mat& mask, int channel);
// Back-projection of a channel histogram (CV_8U, 0..255); hue back-projection is
// zeroed where hue is not trustworthy.
cv::Mat back_project(const cv::Mat& hsv, const cv::Mat& hist, int channel);
// The histogram's main mode, in channel units (hue 0..180, value 0..256).
double main_mode(const cv::Mat& hist, int channel);

double hue_distance(double a, double b);  // on the 180-step OpenCV hue circle

// Pixels of hue within tol of `hue` (wrapping), saturated and bright enough to trust.
cv::Mat hue_band(const cv::Mat& hsv, double hue, double tol);
// The mean hue of the mask's trusted pixels within tol of `hue` (on the hue circle); `hue`
// itself when under a dozen pixels are.
double hue_centre(const cv::Mat& hsv, const cv::Mat& mask, double hue, double tol);
// The shirt's pixels: its main hue within tol, and every colour its histogram holds strongly
// (at least half its peak): the second colour of stripes, checks or a print.
cv::Mat clothes_pixels(const cv::Mat& hsv, const BodyRegion& model, double tol);
// Morphological opening with a disc of `radius` px, by two distance transforms:
// the cost does not grow with the radius (an arm-removing disc is ~20 px).
cv::Mat open_disc(const cv::Mat& mask, double radius);
// Morphological closing with a disc of `radius` px, the same way: cv::morphologyEx with the 27 px
// elliptical kernel the labelling window needs cost 0.38 ms a frame, this 0.16 (the 5x5 chamfer,
// nearer the raster disc, 0.31). tune/ six-cell: 89.4 (kernel), 89.6 (5x5), 88.4 (3x3): within the
// +-1 that any one constant moves it.
cv::Mat close_disc(const cv::Mat& mask, double radius);
// The region's box from its second moments: centroid, principal axis, 4 sigma
// per axis (exact for a filled ellipse; arms and ragged edges barely move it).
cv::RotatedRect moment_box(const cv::Mat& mask);
// moment_box's centre with the axis from the pixels within 0.85 torso depths of it:
// the sleeves' swinging ends tilt the second moments with the gait.
cv::RotatedRect shoulder_box(const cv::Mat& mask, double torso_px);
// The torso the size of `torso`, seen in `mask` with arms and legs beside it: mean shift
// of a flat elliptical kernel of that size, its centre and axis moved to the moments of the
// pixels inside it, started from `torso`. Limbs outside the ellipse do not pull it; on a
// whole torso it stops at its middle and along its axis (a turned kernel sees a lens whose
// axis lies between the two: each step halves the error).
cv::RotatedRect torso_pose(const cv::Mat& mask, cv::RotatedRect torso, int iterations = 6);
// A filled disc on the ground round `c` of `radius` px: an ellipse `aspect` as high as wide on
// a picture whose pixels are not square (packets.hpp), cv::circle's disc on square ones.
void ground_disc(cv::Mat& m, cv::Point c, int radius, double aspect, int value);
// `measured`'s centre and long axis with the model's size (long side = width). On a picture
// of pixel aspect != 1 the model's ground size is kept and shown at the measured angle.
cv::RotatedRect with_model_size(const cv::RotatedRect& measured, const cv::RotatedRect& model, double aspect = 1);
cv::RotatedRect with_model_size(const cv::RotatedRect& measured, cv::Size2f square, double aspect);

// Weights a region's histogram by how unlike its surroundings (`around`, a mask) each colour
// is: P(object | colour) times the object's own share. A shirt near the floor's hue, hair like
// the shirt: the tracker follows what tells them apart. model_value is left as it was.
void discriminate(BodyRegion& r, const cv::Mat& hsv, const cv::Mat& around);
// BodyRegion::colours: P(region | colour) over joint HSV bins, hue x saturation x value.
constexpr int kJointH = 16, kJointS = 8, kJointV = 8;
// From the pixels under `object` and under `around`, equal priors, each histogram smoothed
// over neighbouring bins (an exposure step or shading moves a colour by a bin); 128 where
// neither was seen. Empty when either mask has fewer than 16 pixels.
//   r.colours = joint_likelihood(hsv, shirt_mask, ring_mask);
cv::Mat joint_likelihood(const cv::Mat& hsv, const cv::Mat& object, const cv::Mat& around);
// A model of that shape (another plugin's BodyRegion may carry anything): else none.
inline bool joint_model(const cv::Mat& c) {
  return c.dims == 3 && c.type() == CV_32F && c.size[0] == kJointH && c.size[1] == kJointS && c.size[2] == kJointV;
}
// The likelihood of one HSV pixel (0..255); 128 (no opinion) without a model.
inline int joint_at(const cv::Mat& colours, const cv::Vec3b& p) {
  if (!joint_model(colours)) return 128;
  const int h = std::min(kJointH - 1, p[0] * kJointH / 180), s = p[1] * kJointS / 256, v = p[2] * kJointV / 256;
  return cvRound(colours.at<float>(h, s, v));
}
// The likelihood image (CV_8U) of a model; all 128 without one.
cv::Mat joint_back_project(const cv::Mat& hsv, const cv::Mat& colours);

// HeadSnap, SizeFollow and head_detection_near, which every tracker shares, are the SDK's
// tracker contract (skygraph/contracts/tracker.hpp).

// Fills mean_bgr / sigma_bgr / histogram / model_value of a region from the pixels under mask.
void describe(BodyRegion& r, const cv::Mat& bgr, const cv::Mat& hsv, const cv::Mat& mask, int channel);

// Head radius in pixels for a head of radius_m seen from altitude_m (kBottomCamera, the
// study's camera: 2.91 m across at 3 m); width scales it to other image widths.
double head_radius_px(double radius_m, double altitude_m, int image_width);
double px_per_m(double altitude_m, int image_width);
double px_per_m_y(double altitude_m, int image_height);  // kBottomCamera's view is 2.91 x 2.1 m at 3 m: not square

// A head's colour from above: the Lab mean (8-bit Lab) of the disc within 0.75 r (no floor at its
// rim) and its spread (the channels' standard deviations as one length); ok is false for a disc
// under 9 pixels inside the picture.
struct DiscColour {
  cv::Vec3d lab;
  double spread = 0;
  bool ok = false;
};
DiscColour disc_colour(const cv::Mat& bgr, cv::Point2f c, float r);

// The camera's own motion in the image, from what the drone reports. A ground point moves
// against the drone: forward flight pushes it down the image, flight to the right pushes it
// left; nose-down tilt looks backwards, right roll looks left.
//   EgoMotion ego;  cv::Point2d d = ego.step(state, frame.time_s, frame.image.size());
//   ground_fixed = image_point + ego.total();
class EgoMotion {
 public:
  // What to add to an image point this frame, relative to the last call, to keep it fixed
  // to the ground (pixels). The first call returns 0.
  cv::Point2d step(const DroneState& s, double time_s, cv::Size image);
  cv::Point2d total() const { return total_; }

 private:
  cv::Point2d total_{0, 0};
  double last_time_ = -1;
  cv::Point2d last_tilt_{0, 0};  // tan(roll), tan(pitch)
};

}  // namespace skygraph::vision
