#include "people.hpp"

#include <skygraph/angles.hpp>

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace skygraph::sim {

namespace {
constexpr double kDeg = CV_PI / 180;
constexpr double kTurnTime = 0.3;  // a sudden turn takes this long
}  // namespace

Walker::Walker(const PersonSpec& spec) : spec_(spec), pos_(spec.start), heading_deg_(spec.heading_deg), base_heading_deg_(spec.heading_deg) {
  // A `turn:` becomes a short segment turning at speed; `for:` after it walks on.
  double last_speed = 0;
  for (const auto& s : spec.path) {
    if (s.turn != 0) {
      PathSegment t;
      t.duration_s = kTurnTime;
      t.speed = s.duration_s > 0 ? s.speed : last_speed;
      t.turn_rate = s.turn / kTurnTime;
      segs_.push_back(t);
    }
    if (s.duration_s > 0) {
      PathSegment w = s;
      w.turn = 0;
      segs_.push_back(w);
      last_speed = s.speed;
    }
  }
  if (!segs_.empty() && spec.start_s <= 0) speed_ = segs_.front().speed;  // already walking at t = 0
}

void Walker::step(double dt) {
  t_ += dt;
  if (!present()) return;
  double left = dt;
  while (left > 1e-12) {
    if (seg_ >= segs_.size()) {  // path done: stand still
      speed_ = 0;
      break;
    }
    const PathSegment& s = segs_[seg_];
    const double d = std::min(left, s.duration_s - seg_t_);
    base_heading_deg_ += s.turn_rate * d;
    seg_t_ += d;
    double zig = 0;
    if (s.zigzag > 0) {  // triangle wave: straight legs, sharp corners
      const double p = std::fmod(seg_t_ / s.period, 1.0);
      zig = s.zigzag * (p < 0.5 ? (4 * p - 1) : (3 - 4 * p));
    }
    heading_deg_ = base_heading_deg_ + zig;
    speed_ = s.speed;
    pos_ += cv::Point2d(std::cos(heading_deg_ * kDeg), std::sin(heading_deg_ * kDeg)) * (speed_ * d);
    phase_ += 2 * CV_PI * speed_ * d / Figure::kStride;
    left -= d;
    if (seg_t_ >= s.duration_s - 1e-12) {
      ++seg_;
      seg_t_ = 0;
    }
  }
  heading_deg_ = wrap360(heading_deg_);
}

cv::Point2d Walker::head_position() const {
  const double h = heading_deg_ * kDeg;
  return pos_ + cv::Point2d(std::cos(h), std::sin(h)) * (Figure::kHeadForward * spec_.look.scale);
}

namespace {

constexpr int kShift = 4;

struct Painter {
  cv::Mat& img;
  const cv::Matx23d& A;
  cv::Point2d c;     // body centre
  cv::Point2d f, l;  // forward / left unit vectors (world)

  cv::Point img_px(cv::Point2d w) const {
    return {cvRound((A(0, 0) * w.x + A(0, 1) * w.y + A(0, 2)) * (1 << kShift)),
            cvRound((A(1, 0) * w.x + A(1, 1) * w.y + A(1, 2)) * (1 << kShift))};
  }
  cv::Point2d body(double fwd, double left) const { return c + f * fwd + l * left; }
  // An ellipse in the body frame (axes along forward / left), drawn exactly through A.
  void ellipse(cv::Point2d centre, double half_fwd, double half_left, double rot_deg, const cv::Scalar& col) const {
    std::vector<cv::Point> poly;
    const double r = rot_deg * kDeg;
    const cv::Point2d ff = f * std::cos(r) + l * std::sin(r), ll = l * std::cos(r) - f * std::sin(r);
    for (int k = 0; k < 32; ++k) {
      const double a = k * 2 * CV_PI / 32;
      poly.push_back(img_px(centre + ff * (half_fwd * std::cos(a)) + ll * (half_left * std::sin(a))));
    }
    cv::fillConvexPoly(img, poly, col, cv::LINE_AA, kShift);
  }
};

}  // namespace

namespace {
// The convex part of `poly` inside the convex `clip` (both image points, shifted).
void fill_clipped(cv::Mat& img, const std::vector<cv::Point>& poly, const std::vector<cv::Point>& clip, const cv::Scalar& col) {
  std::vector<cv::Point2f> a(poly.begin(), poly.end()), b(clip.begin(), clip.end()), out;
  if (cv::intersectConvexConvex(a, b, out) <= 0 || out.size() < 3) return;
  std::vector<cv::Point> p(out.size());
  for (size_t i = 0; i < out.size(); ++i) p[i] = cv::Point(cvRound(out[i].x), cvRound(out[i].y));
  cv::fillConvexPoly(img, p, col, cv::LINE_AA, kShift);
}
}  // namespace

void draw_walker(cv::Mat& img, const Walker& w, const cv::Matx23d& A) {
  if (!w.present()) return;
  const Look& look = w.spec().look;
  const double k = look.scale;  // every body measure scales with the person
  const double h = w.heading_deg() * kDeg;
  Painter p{img, A, w.position(), {std::cos(h), std::sin(h)}, {-std::sin(h), std::cos(h)}};
  const double swing = w.speed() > 0.05 ? std::sin(w.gait_phase()) : 0;
  const cv::Scalar shoe(32, 30, 34), skin = look.skin;
  const cv::Scalar& clothes = w.spec().clothes;
  const cv::Scalar sleeve = clothes * 0.85;
  // Feet step out from under the body, opposite to the arms.
  p.ellipse(p.body(0.22 * k * swing, 0.09 * k), 0.13 * k, 0.05 * k, 0, shoe);
  p.ellipse(p.body(-0.22 * k * swing, -0.09 * k), 0.13 * k, 0.05 * k, 0, shoe);
  // Arms swing forward and back at the shoulders' ends; hands show skin. Short sleeves
  // cover the upper arm only; bare arms are skin to the shoulder.
  for (int side : {1, -1}) {
    const double s = side * swing;
    const double y = side * (Figure::kShoulderHalf - 0.01) * k;
    if (look.sleeves == Sleeves::long_sleeves) {
      p.ellipse(p.body(0.16 * k * s, y), 0.16 * k, 0.055 * k, 0, sleeve);
    } else {
      p.ellipse(p.body(0.16 * k * s, y), 0.16 * k, 0.048 * k, 0, skin);
      if (look.sleeves == Sleeves::short_sleeves) p.ellipse(p.body(0.06 * k * s, y), 0.07 * k, 0.058 * k, 0, sleeve);
    }
    p.ellipse(p.body(0.30 * k * s, side * (Figure::kShoulderHalf - 0.02) * k), 0.05 * k, 0.04 * k, 0, skin);
  }
  // A backpack lies on the back behind the shoulder line; a shoulder bag at one hip.
  if (look.bag && look.backpack) p.ellipse(p.body(-0.15 * k, 0), 0.09 * k, 0.15 * k, 0, *look.bag);
  // Torso in the clothes colour, a darker rim so it stands out from the floor.
  const double th = Figure::kTorsoHalf * k, sh = Figure::kShoulderHalf * k;
  p.ellipse(p.body(0, 0), th + 0.012 * k, sh + 0.012 * k, 0, clothes * 0.6);
  p.ellipse(p.body(0, 0), th, sh, 0, clothes);
  if (look.pattern != Pattern::plain) {
    std::vector<cv::Point> torso;
    for (int i = 0; i < 32; ++i) {
      const double a = i * 2 * CV_PI / 32;
      torso.push_back(p.img_px(p.body(th * std::cos(a), sh * std::sin(a))));
    }
    const double w_m = look.pattern_scale_m * k;
    auto quad = [&](double f0, double f1, double l0, double l1) {
      return std::vector<cv::Point>{p.img_px(p.body(f0, l0)), p.img_px(p.body(f1, l0)), p.img_px(p.body(f1, l1)), p.img_px(p.body(f0, l1))};
    };
    if (look.pattern == Pattern::stripes) {  // across the chest, as a striped shirt seen from above
      for (double f = -th; f < th; f += 2 * w_m) fill_clipped(img, quad(f, f + w_m, -sh, sh), torso, look.pattern_colour);
    } else if (look.pattern == Pattern::checks) {
      int i = 0;
      for (double f = -th; f < th; f += w_m, ++i)
        for (double l = -sh + (i % 2) * w_m; l < sh; l += 2 * w_m) fill_clipped(img, quad(f, f + w_m, l, l + w_m), torso, look.pattern_colour);
    } else {  // a print: a few blobs, the same on every frame (from the person's id)
      cv::RNG r(std::uint64_t(w.spec().id) * 7919 + 13);
      for (int i = 0; i < 4; ++i)
        p.ellipse(p.body(r.uniform(-0.6, 0.6) * th, r.uniform(-0.6, 0.6) * sh), w_m * r.uniform(0.5, 1.0), w_m * r.uniform(0.5, 1.2),
                  r.uniform(0.0, 180.0), look.pattern_colour);
    }
  }
  if (look.bag && !look.backpack) p.ellipse(p.body(-0.02 * k, -(sh + 0.05 * k)), 0.12 * k, 0.06 * k, 0, *look.bag);
  // Head slightly ahead of the shoulder line: hair (or a bald head), or a cap with a brim.
  const double r = w.spec().head_radius_m;
  const cv::Point2d head = p.body(Figure::kHeadForward * k, 0);
  if (w.spec().cap) {
    p.ellipse(p.body(Figure::kHeadForward * k + r * 0.75, 0), r * 0.55, r * 0.8, 0, *w.spec().cap * 0.85);  // brim
    p.ellipse(head, r, r, 0, *w.spec().cap);
  } else {
    const cv::Scalar hair = look.bald ? skin : look.hair;
    p.ellipse(head, r, r, 0, hair);
    p.ellipse(head + p.f * (-0.25 * r) + p.l * (0.2 * r), r * 0.35, r * 0.25, 30, hair * 0.6 + cv::Scalar::all(30));  // sheen
  }
}

void draw_silhouette(cv::Mat& mask, const Walker& w, const cv::Matx23d& A, cv::Point2d offset) {
  if (!w.present()) return;
  const double k = w.spec().look.scale, h = w.heading_deg() * kDeg;
  Painter p{mask, A, w.position() + offset, {std::cos(h), std::sin(h)}, {-std::sin(h), std::cos(h)}};
  // A standing body casts a shadow longer than its outline from above: shoulders, head, legs.
  p.ellipse(p.body(0, 0), Figure::kTorsoHalf * k * 1.3, Figure::kBodyHalf * k, 0, cv::Scalar(255));
  p.ellipse(p.body(Figure::kHeadForward * k, 0), w.spec().head_radius_m * 1.1, w.spec().head_radius_m * 1.1, 0, cv::Scalar(255));
}

}  // namespace skygraph::sim
