#include "hough_head.hpp"

#include <iomanip>
#include <iostream>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "cap_model.hpp"
#include "colour.hpp"

namespace skygraph::vision {

// The frame in Lab for one tick's boxes: the searched region converted once when the boxes
// asked for are expected to cover more than it (a full-frame search scores a hundred circles:
// a conversion each cost more than the Hough), else each box on its own (a few candidates
// near a tracked head). cvtColor works pixel by pixel: the same numbers either way.
class LabRegion {
 public:
  LabRegion(const cv::Mat& bgr, cv::Rect region) : bgr_(bgr), region_(region) {}
  const cv::Mat& bgr() const { return bgr_; }
  void expect(double area) { expected_ += area; }
  cv::Mat operator()(const cv::Rect& box) const {
    const bool inside = (box & region_) == box;
    if (inside && lab_.empty() && expected_ >= region_.area()) cv::cvtColor(bgr_(region_), lab_, cv::COLOR_BGR2Lab);
    if (inside && !lab_.empty()) return lab_(box - region_.tl());
    cv::Mat lab;
    cv::cvtColor(bgr_(box), lab, cv::COLOR_BGR2Lab);
    return lab;
  }

 private:
  const cv::Mat& bgr_;
  cv::Rect region_;
  double expected_ = 0;
  mutable cv::Mat lab_;
};

namespace {
// A circle's disc (inner 0.75 r: no floor at the rim) and the ring around it (1.25..1.7 r:
// shoulders and floor): the disc's Lab mean and spread, and how unlike the disc the ring is,
// pixel by pixel (a mean of the ring would let shirt and floor average to the hair's colour,
// and a patch of a shirt, like the rest of the shirt on one side, look as unlike as a head).
struct DiscRing {
  cv::Vec3d disc;
  double spread = 0, contrast = 0;
  bool ok = false;
};
DiscRing disc_ring(const LabRegion& image, cv::Point2f c, float r) {
  DiscRing d;
  const int R = cvCeil(1.7f * r);
  const cv::Rect box = clip(cv::Rect(cvRound(c.x) - R, cvRound(c.y) - R, 2 * R + 1, 2 * R + 1), image.bgr().size());
  if (box.area() < 9) return d;
  const cv::Mat lab = image(box);
  cv::Mat disc = cv::Mat::zeros(box.size(), CV_8U), ring = cv::Mat::zeros(box.size(), CV_8U);
  const cv::Point o(cvRound(c.x) - box.x, cvRound(c.y) - box.y);
  cv::circle(disc, o, std::max(2, cvRound(0.75f * r)), 255, cv::FILLED);
  cv::circle(ring, o, R, 255, cv::FILLED);
  cv::circle(ring, o, cvRound(1.25f * r), 0, cv::FILLED);
  // One pass over the box's pixels, not a dozen whole-box OpenCV calls: 3-5 circles are scored a
  // frame, and this was a fifth of the detector's time while tracking.
  double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
  int n_disc = 0, n_ring = 0;
  for (int y = 0; y < box.height; ++y) {
    const uchar *dm = disc.ptr<uchar>(y), *rm = ring.ptr<uchar>(y);
    const cv::Vec3b* p = lab.ptr<cv::Vec3b>(y);
    for (int x = 0; x < box.width; ++x) {
      n_ring += rm[x] != 0;
      if (!dm[x]) continue;
      ++n_disc;
      for (int k = 0; k < 3; ++k) sum[k] += p[x][k], sq[k] += double(p[x][k]) * p[x][k];
    }
  }
  if (n_disc < 9 || n_ring < 9) return d;
  double spread2 = 0;
  for (int k = 0; k < 3; ++k) {
    d.disc[k] = sum[k] / n_disc;
    spread2 += std::max(0.0, sq[k] / n_disc - d.disc[k] * d.disc[k]);
  }
  d.spread = std::sqrt(spread2);
  // How unlike the disc each ring pixel is (Lab distance, saturating at 45), averaged.
  const float m0 = float(d.disc[0]), m1 = float(d.disc[1]), m2 = float(d.disc[2]);
  double unlike = 0;
  for (int y = 0; y < box.height; ++y) {
    const uchar* rm = ring.ptr<uchar>(y);
    const cv::Vec3b* p = lab.ptr<cv::Vec3b>(y);
    for (int x = 0; x < box.width; ++x) {
      if (!rm[x]) continue;
      const float a = float(p[x][0]) - m0, b = float(p[x][1]) - m1, c2 = float(p[x][2]) - m2;
      unlike += std::min(std::sqrt(a * a + b * b + c2 * c2) / 45.f, 1.f);
    }
  }
  d.contrast = unlike / n_ring;
  d.ok = true;
  return d;
}

// The head's own edge: along rays from the centre, where the colour first departs from the
// middle of the disc by half of what lies outside. Offsets from `c`, one per ray that found it
// (none when the head is cut by the border).
std::vector<cv::Point2f> head_edges(const LabRegion& image, cv::Point2f c, float r) {
  std::vector<cv::Point2f> edges;
  const int R = cvCeil(1.8f * r);
  const cv::Rect box = clip(cv::Rect(cvRound(c.x) - R, cvRound(c.y) - R, 2 * R + 1, 2 * R + 1), image.bgr().size());
  if (box.width < 2 * R + 1 || box.height < 2 * R + 1) return edges;
  const cv::Mat lab = image(box);
  const cv::Point2f o(c.x - float(box.x), c.y - float(box.y));
  cv::Mat inner = cv::Mat::zeros(box.size(), CV_8U);
  cv::circle(inner, cv::Point(cvRound(o.x), cvRound(o.y)), std::max(2, cvRound(0.45f * r)), 255, cv::FILLED);
  const cv::Scalar m = cv::mean(lab, inner);
  const cv::Vec3f mid{float(m[0]), float(m[1]), float(m[2])};
  for (int k = 0; k < 24; ++k) {
    const float a = float(k * CV_PI / 12);
    auto at = [&](float rr) {
      const int x = std::clamp(cvRound(o.x + rr * std::cos(a)), 0, lab.cols - 1), y = std::clamp(cvRound(o.y + rr * std::sin(a)), 0, lab.rows - 1);
      const cv::Vec3b p = lab.at<cv::Vec3b>(y, x);
      return float(cv::norm(cv::Vec3f(p[0], p[1], p[2]) - mid));
    };
    const float outside = at(1.75f * r);
    if (outside < 20) continue;  // nothing unlike the head out there on this ray
    for (float rr = 0.5f * r; rr <= 1.75f * r; rr += 1) {
      if (at(rr) > 0.5f * outside) {
        edges.emplace_back(rr * std::cos(a), rr * std::sin(a));
        break;
      }
    }
  }
  return edges;
}

// Hough's radius is only where the votes agreed; an inner ring of the hair or the sheen can win
// them: the median edge distance is the head's.
float edge_radius(const LabRegion& image, cv::Point2f c, float r) {
  const std::vector<cv::Point2f> e = head_edges(image, c, r);
  if (e.size() < 8) return r;
  std::vector<float> d;
  for (const auto& p : e) d.push_back(float(cv::norm(p)));
  std::nth_element(d.begin(), d.begin() + long(d.size() / 2), d.end());
  return std::clamp(d[d.size() / 2] + 0.5f, 0.7f * r, 1.5f * r);
}

// How high a head's outline is against how wide: the extents of an ellipse fitted to its edge
// points (offsets from its centre), refitted without the points far off the first fit (an
// arm or a dark leg beside dark hair carries a ray or two off the head). <0 when too few rays
// found the edge. A round head seen from above measures the picture's pixel aspect.
double edge_height_ratio(std::vector<cv::Point2f> e) {
  cv::RotatedRect el;
  for (int pass = 0; pass < 2; ++pass) {
    if (e.size() < 12) return -1;
    el = cv::fitEllipseAMS(e);
    if (!(el.size.width > 0 && el.size.height > 0)) return -1;
    const double t = el.angle * CV_PI / 180, c = std::cos(t), s = std::sin(t);
    std::erase_if(e, [&](const cv::Point2f& p) {
      const double dx = p.x - el.center.x, dy = p.y - el.center.y;
      const double u = (c * dx + s * dy) / (el.size.width / 2), v = (-s * dx + c * dy) / (el.size.height / 2);
      return std::abs(std::hypot(u, v) - 1) > 0.12;
    });
  }
  const double A = el.size.width / 2, B = el.size.height / 2, t = el.angle * CV_PI / 180;
  const double c2 = std::cos(t) * std::cos(t), s2 = std::sin(t) * std::sin(t);
  const double w = std::sqrt(A * A * c2 + B * B * s2), h = std::sqrt(A * A * s2 + B * B * c2);
  return w > 0 && std::isfinite(h / w) ? h / w : -1;
}

// Only the AR.Drone 2's bottom stream is a 4:3 picture stretched: 16:9 at 640x360 (its firmware
// scales the QVGA sensor up), or smaller when a recording was shrunk. A larger 16:9 camera is an HD
// one, square pixels: the head's outline is not asked there, for its median over aspect_frames swung
// 0.63-1.1 on a walker going straight along x (the shoulders beside the head move its edge as much as
// the pixels do; unseen/cluttered_4m_several_r1, 1280x720, was measured 0.63 and tracked 2.2 %).
bool sixteen_nine(cv::Size camera) { return std::abs(double(camera.width) / camera.height - 16.0 / 9) <= 0.05; }
bool could_be_stretched(cv::Size camera) { return sixteen_nine(camera) && camera.width <= 640; }

struct HoughSettings {
  bool alt;  // HOUGH_GRADIENT_ALT
  double canny, votes, perfectness;
  int rmin, rmax;
  int level_min;  // a range within an octave is searched with its smallest radius at least this
  int level_cap;  // ... and at most this (0: any; else the picture is shrunk)
};
// Circles in grey (plane 0) and Lab's a and b (1, 2: stretched, a colour step is smaller in
// numbers than a brightness step the eye sees as alike), each plane stretched back to square
// pixels by `aspect`; plane_of says which plane found each.
void find_circles(LabRegion& image, const cv::Rect& roi, const std::array<bool, 3>& use, double aspect, const HoughSettings& h,
                  std::vector<cv::Vec3f>& found, std::vector<size_t>& plane_of) {
  std::array<cv::Mat, 3> planes;
  if (use[0]) cv::cvtColor(image.bgr()(roi), planes[0], cv::COLOR_BGR2GRAY);
  if (use[1] || use[2]) {
    image.expect(roi.area());  // and the candidates' boxes, in most of it
    const cv::Mat lab = image(roi);
    cv::Mat ch;
    for (int i = 1; i < 3; ++i)
      if (use[size_t(i)]) cv::extractChannel(lab, ch, i), ch.convertTo(planes[size_t(i)], CV_8U, 2.0, -128.0);
  }
  // A wide range (the scale not known yet) is searched an octave at a time, each octave on
  // the picture shrunk until its smallest radius is rmin again: HOUGH_GRADIENT's cost grows
  // with the radius and the pixels, so a 50 px head then costs what a 6 px one does, and a
  // range within an octave (the scale locked) is one search at full size, as before, or
  // enlarged until its smallest radius is level_min.
  const bool octave = h.rmax <= 2 * h.rmin + 1;
  int level_min = octave ? std::max(h.rmin, h.level_min) : h.rmin;
  if (octave && h.level_cap > 0) level_min = std::min(level_min, std::max(3, h.level_cap));
  for (size_t i = 0; i < planes.size(); ++i) {
    if (!use[i]) continue;
    for (int lo = h.rmin; lo <= h.rmax; lo *= 2) {
      const int hi = lo * 2 >= h.rmax ? h.rmax : lo * 2;
      const double shrink = double(lo) / level_min;
      const cv::Size size(cvRound(planes[i].cols / shrink), cvRound(planes[i].rows / (aspect * shrink)));
      cv::Mat sized = planes[i], level;
      if (size != sized.size()) cv::resize(planes[i], sized, size, 0, 0, shrink > 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
      cv::GaussianBlur(sized, level, cv::Size(5, 5), 1.2);
      const int level_max = std::max(level_min + 1, cvCeil(hi / shrink));
      std::vector<cv::Vec3f> some;
      if (h.alt)
        cv::HoughCircles(level, some, cv::HOUGH_GRADIENT_ALT, 1.5, level_min * 1.5, h.canny * 3, h.perfectness, level_min, level_max);
      else
        cv::HoughCircles(level, some, cv::HOUGH_GRADIENT, 1, level_min * 1.5, h.canny, h.votes, level_min, level_max);
      for (auto& c : some) c *= float(shrink);
      found.insert(found.end(), some.begin(), some.end());
      plane_of.insert(plane_of.end(), some.size(), i);
      if (hi == h.rmax) break;
    }
  }
}
}  // namespace

double HoughHeadDetector::auto_score(const LabRegion& bgr, const Circle& c) const {
  // No prior on hair or cap: a head from above is a round patch of one colour unlike what
  // is around it. Once the target is confirmed, its own head's colour is the model.
  const DiscRing d = disc_ring(bgr, c.center, c.radius);
  if (!d.ok) return 0;
  const double uniform = std::clamp(1 - d.spread / 40.0, 0.0, 1.0);
  const double contrast = d.contrast;
  if (!learned_) return std::sqrt(uniform * contrast);
  const double like = std::exp(-std::pow(cv::norm(d.disc - head_lab_), 2) / (2 * std::pow(head_spread_ + 8, 2)));
  return std::sqrt(uniform * std::max(like, 0.5 * contrast));
}

void HoughHeadDetector::learn(const LabRegion& bgr, const Target* target, const std::vector<cv::Vec3f>& found, cv::Point2f offset) {
  // The confirmed target's head, whatever it is made of: learned once, refreshed slowly while
  // the circle on it agrees (a redetection then looks for this head, not for black hair).
  if (param(kModel) != "auto" || !target || !target->present || target->head.radius <= 0 || target->missing > 0) return;
  Circle on = target->head;
  if (param(kLearnOn) == "circle") {
    // Only where a circle was found on it this frame, and that circle's disc: the final
    // target's head is sometimes a tracker's guess beside the head (tune
    // outdoors_4m_several_r5 learned lightness 75 for black hair, 24, and then refused the
    // target's own head everywhere).
    double best = 0.5 * target->head.radius;
    bool seen = false;
    for (const auto& c : found) {
      const cv::Point2f centre = cv::Point2f(c[0], c[1]) + offset;
      const double d = cv::norm(centre - target->head.center);
      if (d < best) best = d, on = Circle{centre, c[2], 0}, seen = true;
    }
    if (!seen) return;
  }
  const DiscRing d = disc_ring(bgr, on.center, on.radius);
  if (!d.ok || d.spread > 40) return;
  if (!learned_) {
    head_lab_ = d.disc, head_spread_ = d.spread, learned_ = true;
  } else if (cv::norm(d.disc - head_lab_) < 2 * (head_spread_ + 8)) {
    head_lab_ = 0.95 * head_lab_ + 0.05 * d.disc, head_spread_ = 0.95 * head_spread_ + 0.05 * d.spread;
  }
}

void HoughHeadDetector::open(const RunInfo& run) {
  name_ = run.node_name;
  if (param(kModel) == "auto") {
    channel_ = -1;
  } else if (param(kModel) == "black") {
    // Black hair: brightness concentrated in the darkest quarter.
    model_ = cv::Mat::zeros(kValueBins, 1, CV_32F);
    for (int i = 0; i < kValueBins; ++i) {  // 1 up to V 64, fading to 0 at V 104
      const float v = (i + 0.5f) * 256.f / kValueBins;
      model_.at<float>(i) = 255.f * std::clamp((104.f - v) / 40.f, 0.f, 1.f);
    }
    channel_ = 2;
  } else {
    const CapModel cap = load_cap_model(run.input_file(param(kModel)));
    model_ = cap.histogram;
    channel_ = cap.channel;
  }
}

std::pair<double, double> HoughHeadDetector::radius_range(const DroneState* st, const Target* target, int width) {
  const double m = param(kMargin);
  const double fixed = number_or(param(kAltitude), -1);
  const double alt = (st && st->altitude_m > 0.3) ? st->altitude_m : 0;
  if (fixed > 0) {  // the study's way: the altitude sets the range
    const double r = head_radius_px(param(kHeadRadius), alt > 0 ? alt : fixed, width);
    return {r * (1 - m), r * (1 + m)};
  }
  if (target && target->present && target->head.radius > 0) {
    if (locked_r_ <= 0) locked_r_ = target->head.radius, locked_alt_ = alt;  // confirmed: lock the scale
    lost_ = 0;
  } else if (locked_r_ > 0 && ++lost_ > param(kRelock)) {
    locked_r_ = 0, unconfirmed_ = 0;  // lost too long: it may be seen at any size now
  }
  if (locked_r_ > 0) {
    // The altimeter's ratio, not its value: a biased altimeter still says "twice as high".
    ratio_ = locked_alt_ > 0 && alt > 0 ? locked_alt_ / alt : 1;
    const double r = locked_r_ * ratio_;
    return {r * (1 - m), r * (1 + m)};
  }
  if (alt > 0 && unconfirmed_++ < param(kSeedFrames)) {
    const double r = head_radius_px(param(kHeadRadius), alt, width);
    return {r * (1 - m), r * (1 + m)};
  }
  return {head_radius_px(param(kHeadRadius), param(kAutoMax), width) * (1 - m),
          head_radius_px(param(kHeadRadius), param(kAutoMin), width) * (1 + m)};
}

void HoughHeadDetector::follow_scale(const Target* target, const std::vector<cv::Vec3f>& found, cv::Point2f offset) {
  // The circle on the target's head says how large heads are now: a slow average follows a
  // climb or a person seen larger without one bad circle moving the range.
  // locked_r_ is the radius at the lock's altitude: a circle measured now is taken back there by
  // the altimeter's ratio (else a climb would shrink the range twice: by the ratio and by the circles).
  if (locked_r_ <= 0 || !target || !target->present) return;
  for (const auto& c : found)
    if (cv::norm(cv::Point2f(c[0], c[1]) + offset - target->head.center) < 0.5 * locked_r_ * ratio_) {
      locked_r_ = 0.9 * locked_r_ + 0.1 * c[2] / ratio_;
      return;
    }
}

double HoughHeadDetector::pixel_aspect(const Target* target) {
  const double fixed = number_or(param(kAspect), -1);
  if (fixed > 0) return fixed;
  if (!could_be_stretched(camera_)) {
    if (sixteen_nine(camera_) && !aspect_said_)
      std::cerr << name_ << ": pixel aspect 1 (a " << camera_.width << "x" << camera_.height << " camera: square pixels)\n";
    aspect_said_ = true;
    return 1;
  }
  // auto: square pixels and the stretched 4:3 stream are both tried, a frame each, until a
  // person is confirmed; the one that found that person's head is kept.
  // Then the confirmed person's head measures it (measure_aspect), once for the run: it is the
  // camera's, not the person's.
  if (aspect_samples_ >= param(kAspectFrames)) return aspect_;
  const bool confirmed = target && target->present && target->head.radius > 0;
  if (confirmed && !aspect_locked_) aspect_locked_ = true, aspect_ = last_aspect_;
  if (!confirmed && locked_r_ <= 0) aspect_locked_ = false;
  if (!aspect_locked_) aspect_ = (++aspect_turn_ % 2) ? 1.0 : 0.75;
  last_aspect_ = aspect_;
  return aspect_;
}

void HoughHeadDetector::measure_aspect(const LabRegion& bgr, const Target* target, const std::vector<cv::Vec3f>& found,
                                       cv::Point2f offset) {
  if (param(kAspect) != "auto" || aspect_samples_ >= param(kAspectFrames) || !aspect_locked_ || !target || !target->present ||
      !could_be_stretched(camera_))
    return;
  for (const auto& c : found) {
    const cv::Point2f centre = cv::Point2f(c[0], c[1]) + offset;
    if (cv::norm(centre - target->head.center) >= 0.5 * c[2]) continue;
    const double q = edge_height_ratio(head_edges(bgr, centre, c[2]));
    if (q <= 0) return;
    // The median over frames: a head longer than wide (a brim, a walk along x) and one turned
    // the other way cancel; a frame with a limb across the outline does not count.
    aspect_seen_.push_back(q);
    if (++aspect_samples_ == param(kAspectFrames)) {
      std::nth_element(aspect_seen_.begin(), aspect_seen_.begin() + long(aspect_seen_.size() / 2), aspect_seen_.end());
      const double measured = aspect_seen_[aspect_seen_.size() / 2];
      aspect_ = measured < std::sqrt(0.75) ? 0.75 : 1.0;
      aspect_locked_ = true;
      std::cerr << name_ << ": pixel aspect " << aspect_ << " (the target's head measured " << std::setprecision(2) << measured
                << " as high as wide over " << aspect_samples_ << " frames)\n";
    }
    return;
  }
}

std::array<bool, 3> HoughHeadDetector::planes_to_search(bool tracking) {
  // Grey always, and with edges lab Lab's two colour axes. While tracking (scale locked, target
  // seen last frame) only the plane that has been seeing its head best: one Hough, not three;
  // a plane that misses loses standing and the next one is tried. Lost with the scale still
  // locked (redetecting the same head): the planes that saw it. Searching anyone: all.
  const bool lab = param(kEdges) == "lab";
  std::array<bool, 3> use{true, lab, lab};
  const size_t best = size_t(std::max_element(plane_hits_.begin(), plane_hits_.end()) - plane_hits_.begin());
  if (locked_r_ <= 0) {
    plane_hits_ = {1, 1, 1};
  } else if (lab && plane_hits_[best] >= 0.3) {
    for (size_t i = 0; i < use.size(); ++i) use[i] = tracking ? i == best : plane_hits_[i] >= 0.3;
  }
  if (!tracking && lab && param(kLostPlanes) == "turn") {
    // Not seen: of the planes to search, one this frame and the next one the frame after.
    std::vector<size_t> planes;
    for (size_t i = 0; i < use.size(); ++i)
      if (use[i]) planes.push_back(i);
    const size_t only = planes[size_t(lost_turn_++) % planes.size()];
    for (size_t i = 0; i < use.size(); ++i) use[i] = i == only;
  }
  return use;
}

void HoughHeadDetector::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  const Frame* picture = ctx.try_get(kPicture);
  camera_ = picture ? picture->image.size() : f.image.size();
  if (f.image.empty()) return;  // a frame of no size holds no head: no candidates this tick
  const Target* target = ctx.try_get(kTarget);
  const auto [lo, hi] = radius_range(ctx.try_get(kState), target, f.image.cols);
  const double r = (lo + hi) / 2;
  const int rmin = std::max(3, int(lo)), rmax = std::max(rmin + 1, int(std::ceil(hi)));

  cv::Rect roi(0, 0, f.image.cols, f.image.rows);
  // Near a prediction while the target is seen; the whole frame once it is only extrapolated.
  if (const Prediction* p = ctx.try_get(kAround); p && !p->predicted_only) {
    const float half = float(param(kSearch) * 4 * r);
    const cv::Rect near = around(p->position, half, half, f.image.size());
    if (near.width > 2 * rmax && near.height > 2 * rmax) roi = near;
  }
  const bool tracking = param(kEdges) == "lab" && locked_r_ > 0 && target && target->present;
  const std::array<bool, 3> use = planes_to_search(tracking);
  // Pixels that are not square (the AR.Drone 2's 4:3 bottom camera stretched into 640x360)
  // make heads ellipses: the circles are sought in the picture stretched back.
  const double aspect = pixel_aspect(target);
  std::vector<cv::Vec3f> found;
  std::vector<size_t> plane_of;
  const bool whole = roi == cv::Rect(0, 0, f.image.cols, f.image.rows);
  const HoughSettings hs{param(kMethod) == "gradient_alt", param(kCanny), param(kVotes), param(kPerfectness), rmin, rmax,
                         whole ? param(kMinLevelRadius) : 0, locked_r_ > 0 && whole && !tracking ? param(kLostLevelRadius) : 0};
  LabRegion lab(f.image, roi);
  find_circles(lab, roi, use, aspect, hs, found, plane_of);
  lab.expect(double(found.size()) * std::pow(2 * 1.7 * rmax, 2));  // a disc and its ring each
  if (tracking) {
    // Which searched planes put a circle on the head this frame.
    std::array<bool, 3> hit{false, false, false};
    for (size_t k = 0; k < found.size(); ++k) {
      const cv::Point2f c(found[k][0] + float(roi.x), found[k][1] * float(aspect) + float(roi.y));
      hit[plane_of[k]] = hit[plane_of[k]] || cv::norm(c - target->head.center) < 0.5 * target->head.radius;
    }
    for (size_t i = 0; i < plane_hits_.size(); ++i)
      if (use[i]) plane_hits_[i] = 0.8 * plane_hits_[i] + (hit[i] ? 0.2 : 0);
  }

  if (aspect != 1)
    for (auto& c : found) c[1] *= float(aspect);
  measure_aspect(lab, target, found, cv::Point2f(float(roi.x), float(roi.y)));
  follow_scale(target, found, cv::Point2f(float(roi.x), float(roi.y)));
  learn(lab, target, found, cv::Point2f(float(roi.x), float(roi.y)));
  const cv::Mat bgr = f.image(roi);
  Circles out;
  out.pixel_aspect = aspect;
  for (const auto& c : found) {
    if (channel_ < 0) {
      const cv::Point2f centre(c[0] + roi.x, c[1] + roi.y);
      // Unlocked, the size is being measured: the head's own edge, not Hough's guess.
      const float radius = locked_r_ > 0 ? c[2] : edge_radius(lab, centre, c[2]);
      const Circle cand{centre, radius, 0};
      const double sim = auto_score(lab, cand);
      if (sim >= param(kMinScore)) out.items.push_back(Circle{cand.center, cand.radius, float(sim)});
      continue;
    }
    const int rr = std::max(2, cvRound(c[2] * 0.8f));  // inner part: no floor at the rim
    const cv::Rect box = clip(cv::Rect(cvRound(c[0]) - rr, cvRound(c[1]) - rr, 2 * rr + 1, 2 * rr + 1), bgr.size());
    if (box.area() < 9) continue;
    cv::Mat mask = cv::Mat::zeros(box.size(), CV_8U), hsv;
    cv::circle(mask, cv::Point(cvRound(c[0]) - box.x, cvRound(c[1]) - box.y), rr, 255, cv::FILLED);
    cv::cvtColor(bgr(box), hsv, cv::COLOR_BGR2HSV);  // only where a circle is: most of the region has none
    const cv::Mat h = histogram(hsv, mask, channel_);
    // Similarity: the circle's pixels weighted by the model's likelihood (1 at its mode).
    double mass = 0, sim = 0, qmax = 0;
    cv::minMaxLoc(model_, nullptr, &qmax);
    for (int i = 0; i < h.rows; ++i) mass += h.at<float>(i);
    for (int i = 0; i < h.rows; ++i) sim += h.at<float>(i) * model_.at<float>(i) / std::max(qmax, 1e-6);
    sim = mass > 0 ? sim / mass : 0;
    if (sim < param(kMinScore)) continue;
    out.items.push_back(Circle{cv::Point2f(c[0] + roi.x, c[1] + roi.y), c[2], float(sim)});
  }
  // Stable: on a tie the lightness plane's circle (found first) is kept, its centre the surest.
  std::stable_sort(out.items.begin(), out.items.end(), [](const Circle& a, const Circle& b) { return a.score > b.score; });
  // One head, one candidate: a wide radius range finds circles inside circles.
  std::vector<Circle> kept;
  for (const auto& c : out.items)
    if (std::none_of(kept.begin(), kept.end(), [&](const Circle& k) { return cv::norm(k.center - c.center) < 0.9 * std::max(k.radius, c.radius); }))
      kept.push_back(c);
  out.items = std::move(kept);
  if (int(out.items.size()) > param(kMax)) out.items.resize(size_t(param(kMax)));
  ctx.emit(kHeads, std::move(out));
}

}  // namespace skygraph::vision
