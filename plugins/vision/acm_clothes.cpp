#include "acm_clothes.hpp"

#include <opencv2/imgproc.hpp>

#include "colour.hpp"

namespace skygraph::vision {

namespace {
// A torso seen from above without the arms (m): shoulders 0.44 wide; its core 0.36 (the chest
// between the arm holes). With body_depth they size the smallest clothes a person has and the
// core whose colour is the shirt's.
constexpr double kTorsoWidth = 0.44, kCoreWidth = 0.36;
// The clothes ring a hand (m) beyond the head's rim; the inner ring just outside the hair (x the
// head's radius); a "head" whose middle (half its radius) is more than this share of the clothes'
// hue is in the clothes.
constexpr double kRingReach = 0.07, kInnerRingRadius = 1.4, kSelfColoured = 0.5;
// silhouette_size: widths within this range of the box followed count (beyond: a stranger, the
// floor taken for the person); a re-size by less than kSameSize is none.
constexpr double kMinWidth = 0.6, kMaxWidth = 1.6, kSameSize = 0.02;
// The pixels at 72 points on a circle (those inside the picture), as one row.
// On a ground circle: an ellipse `aspect` as high as wide in the picture (packets.hpp).
cv::Mat circle_samples(const cv::Mat& hsv, cv::Point2f c, double radius, double aspect = 1) {
  std::vector<cv::Vec3b> px;
  for (int k = 0; k < 72; ++k) {
    const double a = k * CV_PI / 36;
    const int x = cvRound(c.x + radius * std::cos(a)), y = cvRound(c.y + radius * aspect * std::sin(a));
    if (x < 0 || y < 0 || x >= hsv.cols || y >= hsv.rows) continue;
    px.push_back(hsv.at<cv::Vec3b>(y, x));
  }
  return px.empty() ? cv::Mat() : cv::Mat(px, true).reshape(3, 1);
}
// A pixel whose hue can be trusted (saturated, not dark) and lies within tol of hue.
bool of_hue(const cv::Vec3b& p, double hue, double tol) { return hue_trusted(p) && hue_distance(p[0], hue) <= tol; }
// Within sqrt(d2) (Lab) of one of the samples (a row of Lab pixels): like the floor they sampled.
bool near_any(const cv::Vec3b& p, const cv::Mat& samples, double d2) {
  for (int j = 0; j < samples.cols; ++j) {
    const cv::Vec3b q = samples.at<cv::Vec3b>(0, j);
    const double a = p[0] - q[0], b = p[1] - q[1], c = p[2] - q[2];
    if (a * a + b * b + c * c < d2) return true;
  }
  return false;
}
cv::Mat lab_of_hsv(const cv::Mat& hsv_row) {
  cv::Mat bgr, lab;
  if (hsv_row.empty()) return lab;
  cv::cvtColor(hsv_row, bgr, cv::COLOR_HSV2BGR);
  cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);
  return lab;
}
}  // namespace

cv::Mat unlike_floor(const cv::Mat& hsv, const cv::Mat& mask, const Circle& head, double ring_px, double floor_distance,
                     double aspect) {
  const cv::Mat outer = lab_of_hsv(circle_samples(hsv, head.center, 3.2 * ring_px, aspect));
  cv::Mat out = mask.clone();
  if (floor_distance <= 0 || outer.cols < 36) return out;
  const cv::Rect box = cv::boundingRect(mask);
  if (box.area() == 0) return out;
  const cv::Mat lab = lab_of_hsv(hsv(box));
  const double d2 = floor_distance * floor_distance;
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x) {
      uchar& m = out.at<uchar>(box.y + y, box.x + x);
      if (m && near_any(lab.at<cv::Vec3b>(y, x), outer, d2)) m = 0;
    }
  return out;
}

double clothes_hue_around(const cv::Mat& hsv, const Circle& head, double ring_px, const RingTest& t) {
  // Sample a ring just outside the head: the shoulders are there whatever the heading.
  const cv::Mat ring = circle_samples(hsv, head.center, ring_px, t.aspect);
  const int samples = ring.cols;
  if (samples < 36) return -1;
  // The floor is learned on the spot, from a ring further out: a ring sample like one of
  // those is floor, whatever the floor looks like (wood, grass, tiles, a photo).
  const cv::Mat outer = circle_samples(hsv, head.center, 3.2 * ring_px, t.aspect);
  std::vector<bool> floor(samples, false);
  if (t.floor_distance > 0 && outer.cols >= 36) {
    const cv::Mat rl = lab_of_hsv(ring), ol = lab_of_hsv(outer);
    for (int i = 0; i < samples; ++i) {
      const cv::Vec3f a = rl.at<cv::Vec3b>(0, i);
      const cv::Vec3b p = ring.at<cv::Vec3b>(0, i);
      const bool by_hue = t.hues_apart && hue_trusted(p);
      for (int j = 0; j < ol.cols && !floor[i]; ++j) {
        const cv::Vec3b q = outer.at<cv::Vec3b>(0, j);
        floor[i] = cv::norm(a - cv::Vec3f(ol.at<cv::Vec3b>(0, j))) < t.floor_distance &&
                   !(by_hue && hue_trusted(q) && hue_distance(p[0], q[0]) > t.tol);
      }
    }
  }
  std::vector<double> hues;
  int clothes = 0;
  for (int i = 0; i < samples; ++i) {
    if (floor[i]) continue;
    ++clothes;
    const cv::Vec3b p = ring.at<cv::Vec3b>(0, i);
    if (hue_trusted(p)) hues.push_back(p[0]);
  }
  if (hues.empty()) return -1;
  double best = -1;
  int best_n = 0;
  for (double h : hues) {
    int n = 0;
    for (double g : hues) n += hue_distance(h, g) <= t.tol;
    if (n > best_n) best_n = n, best = h;
  }
  // The shoulders cover both sides of the head: what is not floor must take a good share of
  // the ring, the main hue a good share of that (a pattern's other colour may be the rest).
  if (clothes < t.min_share * samples || best_n < t.min_share * (t.share_of_trusted ? int(hues.size()) : clothes)) return -1;
  // The floor further out must be another colour, or the "clothes" are the floor.
  int floor_same = 0;
  for (int j = 0; j < outer.cols; ++j) floor_same += of_hue(outer.at<cv::Vec3b>(0, j), best, t.tol);
  return (outer.cols > 0 && floor_same > 0.6 * outer.cols) ? -1 : best;
}

double hue_share_on_circle(const cv::Mat& hsv, cv::Point2f c, double radius, double hue, double tol, double aspect) {
  const cv::Mat px = circle_samples(hsv, c, radius, aspect);
  int same = 0;
  for (int i = 0; i < px.cols; ++i) same += of_hue(px.at<cv::Vec3b>(0, i), hue, tol);
  return px.cols > 0 ? double(same) / px.cols : 0;
}

double shoulder_span(const cv::Mat& clothes, const cv::RotatedRect& torso, double aspect) {
  std::vector<cv::Point> pts;
  cv::findNonZero(clothes, pts);
  if (pts.size() < 20) return -1;
  // Along the shoulder line on the ground (square pixels), the torso's long side.
  const double t = (torso.angle + (torso.size.width >= torso.size.height ? 0 : 90)) * CV_PI / 180;
  const double ux = std::cos(t), uy = std::sin(t) / aspect, n = std::hypot(ux, uy);
  std::vector<float> along;
  along.reserve(pts.size());
  for (const auto& p : pts) along.push_back(float(((p.x - torso.center.x) * ux + (p.y - torso.center.y) / aspect * uy) / n));
  // The 2nd to the 98th percentile: a stray pixel of the floor's hue does not widen it.
  std::sort(along.begin(), along.end());
  return double(along[along.size() * 98 / 100] - along[along.size() * 2 / 100]);
}

double silhouette_span(const cv::Mat& hsv, const cv::RotatedRect& torso, const Circle& head, double hue, double tol, double ring_px,
                       double band_px, double reach_px, double floor_distance, double aspect, double gap_px) {
  const cv::Mat floor = lab_of_hsv(circle_samples(hsv, head.center, 3.2 * ring_px, aspect));
  if (floor_distance <= 0 || floor.cols < 36 || reach_px < 4) return -1;
  // Along the shoulder line and across it, on the ground (square pixels), as shoulder_span:
  // g is the ground's unit direction, u and v one ground pixel along and across, in the picture.
  const double t = (torso.angle + (torso.size.width >= torso.size.height ? 0 : 90)) * CV_PI / 180;
  const cv::Point2d g = [&] {
    const cv::Point2d e(std::cos(t), std::sin(t) / aspect);
    return e / cv::norm(e);
  }();
  const cv::Point2d u(g.x, g.y * aspect), v(-g.y, g.x * aspect);
  // The head sits on the body's middle line: across the shoulders it places the middle
  // better than the outline (an arm or a shadow pulls the outline's centre aside).
  const double along = (head.center.x - torso.center.x) * g.x + (head.center.y - torso.center.y) / aspect * g.y;
  const cv::Point2d mid(torso.center.x + along * u.x, torso.center.y + along * u.y);
  const cv::Rect win = clip(cv::Rect(cvRound(mid.x - reach_px - 2), cvRound(mid.y - reach_px * aspect - 2),
                                     cvRound(2 * reach_px + 5), cvRound(2 * reach_px * aspect + 5)),
                            hsv.size());
  if (win.area() == 0) return -1;
  cv::Mat bgr, lab;
  cv::cvtColor(hsv(win), bgr, cv::COLOR_HSV2BGR);
  cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);
  const double d2 = floor_distance * floor_distance;
  const auto person_at = [&](cv::Point2d off) {  // off: picture pixels from the middle
    const int x = cvRound(mid.x + off.x) - win.x, y = cvRound(mid.y + off.y) - win.y;
    if (x < 0 || y < 0 || x >= lab.cols || y >= lab.rows) return false;
    // The clothes, whatever the floor; anything else unlike every floor sample.
    return of_hue(hsv.at<cv::Vec3b>(y + win.y, x + win.x), hue, tol) || !near_any(lab.at<cv::Vec3b>(y, x), floor, d2);
  };
  // From the middle outwards on each side: the last column across the chest where most of
  // the band is not floor, until a gap of floor wider than gap_px (arms, hands and sleeves count).
  const int gap = std::max(2, cvRound(gap_px));
  double side[2];
  for (int s = 0; s < 2; ++s) {
    const double dir = s ? -1 : 1;
    int last = 0;
    for (int r = 1; r <= cvRound(reach_px) && (r <= head.radius || r - last <= gap); ++r) {
      int hits = 0;
      for (int k = -2; k <= 2; ++k) hits += person_at(u * (dir * r) + v * (k * band_px / 2));
      if (hits >= 3) last = r;
    }
    if (last >= cvRound(reach_px) || last <= head.radius) return -1;  // no floor reached, or no body beside the head
    side[s] = last + 0.5;
  }
  // The two sides must agree: one side short is a sleeve of the floor's colour, one long a
  // cast shadow or a bag (on the tuning set, unequal sides were as often wrong one way as the other).
  const double lo = std::min(side[0], side[1]), hi = std::max(side[0], side[1]);
  return hi > 1.25 * lo ? -1 : lo + hi;
}

cv::RotatedRect torso_box(const cv::Mat& clothes, double torso_px) {
  // A disc wider than a swinging arm, narrower than the chest.
  const cv::Mat opened = open_disc(clothes, torso_px * 0.3);
  const cv::RotatedRect box = shoulder_box(opened, torso_px);
  return box.size.area() > 0 ? box : moment_box(clothes);
}

ClothesFit fit_clothes(const cv::Mat& hsv, const Circle& head, double hue, double tol,
                       double start_px, double torso_px, int points, const SnakeParams& sp, double aspect) {
  ClothesFit fit;
  fit.hue = hue;
  // Clothes-likeness: pixels of that hue, smoothed; its gradient is the snake's image energy.
  const cv::Rect win = clip(cv::Rect(cvRound(head.center.x - start_px - 6), cvRound(head.center.y - start_px - 6),
                                     cvRound(2 * start_px + 12), cvRound(2 * start_px + 12)),
                            hsv.size());
  const cv::Mat like = hue_band(hsv(win), hue, tol);
  const cv::Mat mag = edge_strength(like);
  const cv::Point2f off(float(win.x), float(win.y));
  auto init = ellipse_points(head.center - off, float(start_px), float(start_px * aspect), 0, points);
  auto local = greedy_snake(mag, init, sp);
  fit.contour.reserve(local.size());
  for (auto& p : local) fit.contour.push_back(p + off);
  // Clothes pixels: inside the contour and of the clothes hue.
  cv::Mat inside = cv::Mat::zeros(hsv.size(), CV_8U);
  std::vector<cv::Point> poly;
  for (auto& p : fit.contour) poly.emplace_back(cvRound(p.x), cvRound(p.y));
  cv::fillPoly(inside, std::vector<std::vector<cv::Point>>{poly}, 255);
  fit.mask = inside.clone();
  cv::Mat hue_ok = cv::Mat::zeros(hsv.size(), CV_8U);
  like.copyTo(hue_ok(win));
  fit.mask &= hue_ok;
  // Seen from above the head covers the middle of the torso (and a dark seam may ring it):
  // the torso's shape is the clothes with the head's disc filled in, or the opening that
  // removes the arms may cut the shirt into pieces round the head.
  cv::Mat body = fit.mask.clone();
  ground_disc(body, head.center, cvRound(1.15 * head.radius), aspect, 255);
  fit.torso = torso_box(body & inside, torso_px);
  return fit;
}

double AcmClothes::px_per_m_at(const Circle& head, const DroneState* st, int width) const {
  const double fixed = number_or(param(kAltitude), -1);
  const double alt = (st && st->altitude_m > 0.3) ? st->altitude_m : 0;
  if (fixed > 0) return px_per_m(alt > 0 ? alt : fixed, width);
  // Auto: the head is the yardstick; a drone state's altitude is steadier while it agrees.
  const double from_head = head.radius / param(kHeadRadius);
  if (alt > 0) {
    const double from_alt = px_per_m(alt, width);
    if (std::abs(from_head / from_alt - 1) <= param(kScaleTol)) return from_alt;
  }
  return from_head;
}

double AcmClothes::ring_px(const Circle& head, double ppm) { return head.radius + kRingReach * ppm; }

void AcmClothes::add_width(const cv::Mat& hsv, const cv::RotatedRect& torso, const Circle& head, double hue, double ppm,
                           double box_px, double aspect) {
  const double span = silhouette_span(hsv, torso, head, hue, 2 * param(kHueTol), ring_px(head, ppm),
                                      0.25 * param(kBodyDepth) * ppm, 0.9 * box_px, param(kFloorDistance), aspect,
                                      param(kSilhouetteGap) * ppm);
  if (span > kMinWidth * box_px && span < kMaxWidth * box_px) widths_.push_back(span / box_px);
}

void AcmClothes::refine_size(Context& ctx, const Target* last) {
  // Measured on the previous picture, where the final target of that tick was: this tick's
  // trackers have not run yet, and a walker moves a few pixels a frame.
  const DroneState* st = ctx.try_get(kState);
  if (last && last->present && last->missing == 0 && last->body.size.area() > 0 && last->head.radius > 0 && !prev_.empty()) {
    const double ppm = px_per_m_at(last->head, st, prev_.cols), ring = ring_px(last->head, ppm);
    const cv::Size2f sq = square_size(last->body, model_aspect_);
    const double along = std::max(sq.width, sq.height);
    // Only round the target (the floor's ring, the reach along the shoulders) is converted.
    const int half = cvRound(std::max(3.2 * ring, 0.9 * along + cv::norm(last->head.center - last->body.center)) + 4);
    const cv::Rect roi = clip(cv::Rect(cvRound(last->head.center.x) - half, cvRound(last->head.center.y) - half, 2 * half + 1, 2 * half + 1), prev_.size());
    if (roi.area() > 0) {
      cv::Mat hsv;
      cv::cvtColor(prev_(roi), hsv, cv::COLOR_BGR2HSV);
      const cv::Point2f o(float(roi.x), float(roi.y));
      const cv::RotatedRect torso(last->body.center - o, last->body.size, last->body.angle);
      add_width(hsv, torso, Circle{last->head.center - o, last->head.radius, 0}, model_.model_value, ppm, along, model_aspect_);
    }
    if (widths_.size() >= size_t(kMeasures)) {
      // The median, against the box followed now: that box follows the head's size, so
      // widths measured on frames a climb apart still compare.
      std::vector<double> w = widths_;
      std::nth_element(w.begin(), w.begin() + long(w.size() / 2), w.end());
      double k = std::pow(w[w.size() / 2], param(kSilhouette));
      if (!param(kSilhouetteGrow)) k = std::min(k, 1.0);
      // A new model restarts the body tracker: only for a size that changes.
      if (std::abs(k - 1) > kSameSize) {
        BodyRegion body = model_;
        body.box = with_model_size(last->body, cv::Size2f(float(sq.width * k), float(sq.height * k)), model_aspect_);
        ctx.emit(kBody, std::move(body));
      }
      measure_left_ = 0;
    }
  }
  if (--measure_left_ <= 0) {
    prev_.release();
    return;
  }
  ctx.get(kFrame).image.copyTo(prev_);  // into the buffer already held
}

void AcmClothes::process(Context& ctx) {
  const Target* last = ctx.try_get(kLast);
  const bool lost_long = last && !last->present && param(kReacquire) > 0 && last->missing >= param(kReacquire);
  const Circles& heads = ctx.get(kHeads);
  const double aspect = heads.pixel_aspect;  // the one the detector saw the heads with
  // The detector measured the pixels other than the model was taken with: the same person's
  // model again, in the picture's true geometry.
  const bool new_aspect = acquired_ && !lost_long && last && last->present && aspect != model_aspect_;
  if (acquired_ && !lost_long && !new_aspect) {
    if (measure_left_ > 0) refine_size(ctx, last);
    return;
  }
  const Frame& f = ctx.get(kFrame);
  if (heads.items.empty() || f.image.empty()) return;  // nothing to acquire from
  const DroneState* st = ctx.try_get(kState);
  cv::Mat hsv;
  cv::cvtColor(f.image, hsv, cv::COLOR_BGR2HSV);
  SnakeParams sp;
  sp.alpha = param(kAlpha), sp.beta = param(kBeta), sp.gamma = param(kGamma);
  std::vector<Circle> order = heads.items;  // best first, as the detector sorts them
  if (param(kPick) == "center") {
    const cv::Point2f c(f.image.cols / 2.f, f.image.rows / 2.f);
    std::stable_sort(order.begin(), order.end(), [&](const Circle& a, const Circle& b) {
      return cv::norm(a.center - c) < cv::norm(b.center - c);
    });
  }
  if (new_aspect) {
    std::erase_if(order, [&](const Circle& h) { return cv::norm(h.center - last->head.center) > 2 * last->head.radius; });
    std::sort(order.begin(), order.end(), [&](const Circle& a, const Circle& b) {
      return cv::norm(a.center - last->head.center) < cv::norm(b.center - last->head.center);
    });
  }
  bool centred = param(kPick) == "center" && !new_aspect;  // only the head nearest the centre is retried
  const cv::Point2f middle(f.image.cols / 2.f, f.image.rows / 2.f);
  const double zone = param(kCentreZone);
  // The head in the middle may be missed by the detector on a frame (a child's small head, a
  // checked shirt round it): before anyone is acquired, such a frame waits too, rather than take
  // the first head further out (tune outdoors_3m_several_r6 at 640x360: a walker at the edge on frame 1).
  const auto central_at = [&](const Circle& h) { return cv::norm(h.center - middle) <= zone * std::min(f.image.cols, f.image.rows); };
  if (centred && !acquired_ && zone > 0 && !order.empty() && !central_at(order.front()) && ++centre_misses_ <= param(kCentreRetries)) return;
  for (const Circle& h : order) {
    if (&h != &order.front()) centred = false;
    const bool central = centred && central_at(h);
    // Strict for its first centre_retries misses (a sleeve's end beside the head is a circle
    // too, and the head may be found a frame later), looser for as many more.
    const bool loose = central && centre_misses_ >= param(kCentreRetries);
    const int wait = (central ? 2 : 1) * param(kCentreRetries);  // misses the centre head is retried for
    const double ppm = px_per_m_at(h, st, f.image.cols);
    // The first head (in that order) with clothes under it is the target, as in the study.
    RingTest ring{param(kMinClothes) * (loose ? 0.75 : 1.0), param(kHueTol), param(kFloorDistance), aspect};
    ring.share_of_trusted = loose;
    const double ring_px = AcmClothes::ring_px(h, ppm);
    double hue = clothes_hue_around(hsv, h, ring_px, ring);
    if (hue < 0 && param(kInnerRing) && kInnerRingRadius * h.radius < ring_px - 2) {
      // A narrow torso (a child, a slim adult) with bare arms: a hand beyond the head the ring
      // passes arms and floor; just outside the hair it still crosses the shoulders. Dark
      // clothes are close in Lab to the shadows on the floor whatever their hues, so there a
      // colour whose hue differs from the floor sample's is not floor. Looser, so the "head"
      // must not be of the clothes' colour itself (a circle in a shirt: a cap of the shirt's
      // hue passes the first ring).
      ring.hues_apart = true;
      hue = clothes_hue_around(hsv, h, kInnerRingRadius * h.radius, ring);
    }
    // Judged loosely, a circle inside the shirt must not pass for a head on it.
    if (hue >= 0 && (loose || ring.hues_apart) &&
        hue_share_on_circle(hsv, h.center, 0.5 * h.radius, hue, param(kHueTol), aspect) > kSelfColoured)
      hue = -1;
    if (hue < 0) {
      if (central && ++centre_misses_ <= wait) return;
      continue;
    }
    // Head and clothes must agree on the scale: a whole person reaches less than start_radius
    // from the head. Clothes all round that far out mean this "head" is too small for them
    // (a circle inside a head, a button): not this person's head.
    if (hue_share_on_circle(hsv, h.center, param(kStart) * ppm, hue, param(kHueTol), aspect) > param(kMaxReach)) continue;
    ClothesFit fit = fit_clothes(hsv, h, hue, param(kHueTol), param(kStart) * ppm, param(kBodyDepth) * ppm, param(kPoints), sp, aspect);
    if (fit.torso.size.area() < 0.25 * (kTorsoWidth * param(kBodyDepth)) * ppm * ppm * aspect) {  // too little clothes: not a person
      // Unless it is the one the drone started over: clothes under its head, the outline
      // did not converge this time (noise). Try it again on the next frames before
      // settling for someone further out.
      if (centred && ++centre_misses_ <= wait) return;
      continue;
    }
    BodyRegion body;
    // Centre and shoulder axis from the clothes; the size from the camera model, as
    // the study starts from the body's known thickness (sleeves make measured sizes noisy).
    cv::Size2f size(float(param(kBodyWidth) * ppm), float(param(kBodyDepth) * ppm));
    if (param(kMeasureWidth)) {
      // People are not all one size (a child, a tall adult) and a cap makes the head look
      // larger: the outline's own span across the shoulders goes halves with the camera model.
      const double span = shoulder_span(fit.mask, fit.torso, aspect);
      if (span > 0.5 * size.width && span < 2 * size.width) size *= float(std::sqrt(span / size.width));
    }
    // A body model wider than most of the picture is no model of a person to track (a
    // mis-measured scale, or a drone too low): refused, the next frames try again.
    if (size.width > 0.8f * float(std::min(f.image.cols, f.image.rows))) continue;
    body.box = with_model_size(fit.torso, size, aspect);
    body.pixel_aspect = aspect;
    body.contour = fit.contour;
    cv::Mat shirt = fit.mask;
    if (param(kWholeShirt)) {
      // The chest inside the outline (shoulder line minus the upper arms, the head left out):
      // every colour whose hue can be trusted there. Arms (skin) and floor stay out.
      shirt = cv::Mat::zeros(hsv.size(), CV_8U);
      std::vector<cv::Point> poly;
      for (auto& p : fit.contour) poly.emplace_back(cvRound(p.x), cvRound(p.y));
      cv::fillPoly(shirt, std::vector<std::vector<cv::Point>>{poly}, 255);
      cv::Mat chest = cv::Mat::zeros(hsv.size(), CV_8U);
      const cv::RotatedRect core = with_model_size(fit.torso, cv::Size2f(float(kCoreWidth * ppm), float(param(kBodyDepth) * ppm * 0.8)), aspect);
      cv::ellipse(chest, core, cv::Scalar(255), cv::FILLED);
      shirt &= chest & hue_mask(hsv);
      ground_disc(shirt, h.center, cvRound(1.2 * h.radius), aspect, 0);
      if (cv::countNonZero(shirt) < cv::countNonZero(fit.mask)) shirt = fit.mask;
    }
    describe(body, f.image, hsv, shirt, 0);
    // The ring samples a thin band across the shoulders (shading, arms, the floor's edge pull
    // it off); the shirt the snake extracted is the shirt: its own pixels of that hue centre it.
    if (param(kModelHue) == "shirt") hue = hue_centre(hsv, shirt, hue, 2 * param(kHueTol));
    body.model_value = hue;
    BodyRegion head;
    head.box = cv::RotatedRect(h.center, image_size(cv::Size2f(2 * h.radius, 2 * h.radius), 0, aspect), 0);
    head.pixel_aspect = aspect;
    cv::Mat hm = cv::Mat::zeros(hsv.size(), CV_8U);
    ground_disc(hm, h.center, std::max(2, cvRound(h.radius * 0.8)), aspect, 255);
    // A saturated head of one hue is a cap (or coloured hair): track its hue; other hair is
    // tracked by brightness. Dark grey hair under sensor noise has as many trusted pixels, but
    // their hues scatter: on the tuning set the heads taken for caps held 78-100 % of their
    // trusted pixels within 10 of the main hue, except three of dark hair at 4 m (16-23 %),
    // whose "cap" model existence then never found again (outdoors_4m_several_r5: 0 %).
    constexpr double kCapSaturated = 0.5, kCapOneHue = 0.5, kCapHueTol = 10;
    const cv::Mat trusted = hue_mask(hsv) & hm;
    const int sat = cv::countNonZero(trusted);
    bool cap = sat > kCapSaturated * cv::countNonZero(hm);
    if (cap) {
      const double mode = main_mode(histogram(hsv, trusted, 0), 0);
      cap = cv::countNonZero(hue_band(hsv, mode, kCapHueTol) & trusted) >= kCapOneHue * sat;
    }
    describe(head, f.image, hsv, cap ? trusted : hm, cap ? 0 : 2);
    if (param(kDiscriminative)) {
      // The head against its shoulders and the floor beside them; the shirt against the floor
      // around the outline (the snake's contour, grown by a chest depth).
      cv::Mat ring = cv::Mat::zeros(hsv.size(), CV_8U);
      ground_disc(ring, h.center, cvRound(2.2 * h.radius), aspect, 255);
      ground_disc(ring, h.center, cvRound(1.3 * h.radius), aspect, 0);
      discriminate(head, hsv, ring);
      cv::Mat inside = cv::Mat::zeros(hsv.size(), CV_8U), outside;
      std::vector<cv::Point> poly;
      for (auto& p : body.contour) poly.emplace_back(cvRound(p.x), cvRound(p.y));
      cv::fillPoly(inside, std::vector<std::vector<cv::Point>>{poly}, 255);
      const int grow = std::max(3, cvRound(param(kBodyDepth) * ppm));
      cv::dilate(inside, outside, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * grow + 1, 2 * grow + 1)));
      outside &= ~inside;
      ground_disc(outside, h.center, cvRound(1.3 * h.radius), aspect, 0);
      discriminate(body, hsv, outside);
      // Joint colours (the trackers, existence and labelling use them): the shirt against the
      // same surroundings; the head against everything within a shoulder width of it (shirt,
      // arms, floor), so existence no longer sees a head in a tracker that slid onto the floor.
      // The shirt's pixels are those of its hue band inside the outline; floor of that hue the
      // outline took in would teach the model the floor: what looks like the floor further out
      // (as the ring test learns it) is left out.
      body.colours = joint_likelihood(hsv, unlike_floor(hsv, shirt, h, ring_px, param(kFloorDistance), aspect), outside);
      cv::Mat near = cv::Mat::zeros(hsv.size(), CV_8U);
      ground_disc(near, h.center, std::max(cvRound(2.2 * h.radius), cvRound(param(kBodyWidth) * ppm)), aspect, 255);
      ground_disc(near, h.center, cvRound(1.3 * h.radius), aspect, 0);
      head.colours = joint_likelihood(hsv, hm, near);
    }
    if (param(kSilhouette) > 0) {
      // The first of the measures that will size this model (refine_size).
      widths_.clear();
      measure_left_ = kMeasureFrames;
      add_width(hsv, fit.torso, h, body.model_value, ppm, size.width, aspect);
      model_ = body;
      prev_ = f.image.clone();
    }
    ctx.emit(kBody, std::move(body));
    ctx.emit(kHead, std::move(head));
    acquired_ = true;
    model_aspect_ = aspect;
    return;
  }
}

}  // namespace skygraph::vision
