#include "pf_redetect.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

#include "colour.hpp"

namespace skygraph::vision {

void PfRedetect::learn_head(const cv::Mat& bgr, const Circle& head) {
  // Learned once, then refreshed slowly while the tracked head agrees (a frame on the shoulder
  // or a neighbour's head does not move it).
  const DiscColour d = disc_colour(bgr, head.center, head.radius);
  if (!d.ok || d.spread > 40) return;
  if (!head_known_) {
    head_lab_ = d.lab, head_spread_ = d.spread, head_known_ = true;
  } else if (cv::norm(d.lab - head_lab_) < 2 * (head_spread_ + 8)) {
    head_lab_ = 0.95 * head_lab_ + 0.05 * d.lab, head_spread_ = 0.95 * head_spread_ + 0.05 * d.spread;
  }
}

bool PfRedetect::same_head(const cv::Mat& bgr, const Circle& head) const {
  if (!head_known_ || param(kSameHead) <= 0) return true;
  const DiscColour d = disc_colour(bgr, head.center, head.radius);
  if (!d.ok) return true;  // nothing to tell by
  // Lightness counted half: a shadow or an exposure step darkens a head, it does not recolour it.
  const cv::Vec3d e = d.lab - head_lab_;
  return std::hypot(0.5 * e[0], e[1], e[2]) <= param(kSameHead) * (head_spread_ + 8);
}

void PfRedetect::process(Context& ctx) {
  Target t = ctx.get(kTarget);
  const Frame& f = ctx.get(kFrame);
  if (t.present) {
    active_ = false;
    // Hough circles are sharper than a brightness tracker: snap to one that is right there.
    if (const Circles* heads = ctx.try_get(kHeads)) {
      const Circle* best = nullptr;
      double bd = t.head.radius;
      for (const auto& h : heads->items)
        if (const double d = cv::norm(h.center - t.head.center); d < bd) bd = d, best = &h;
      if (best) t.head = *best;
    }
    if (param(kSameHead) > 0 && t.head.radius > 0 && t.missing == 0 && f.image.type() == CV_8UC3) learn_head(f.image, t.head);
    return ctx.emit(kOut, t);
  }
  if (f.image.type() != CV_8UC3) throw Error("frame must be 8-bit BGR (CV_8UC3), got type " + std::to_string(f.image.type()));
  const BodyRegion& model = ctx.get(kBody);
  const Target* last = ctx.try_get(kLast);
  const int n = param(kParticles);
  // A damaged model (NaN or absurd sizes) must not poison the cloud: clamp what scatters it.
  const float raw = std::max(model.box.size.width, model.box.size.height);
  const float size = std::isfinite(raw) ? std::clamp(raw, 4.f, float(std::max(f.image.cols, f.image.rows))) : 40.f;
  if (!active_) {  // scatter around where the target was last seen
    cv::Point2f c = last ? last->body.center : t.body.center;
    if (!std::isfinite(c.x) || !std::isfinite(c.y)) c = {f.image.cols / 2.f, f.image.rows / 2.f};
    p_.assign(size_t(n), {});
    for (auto& q : p_) {
      q.x = c.x + float(rng_.gaussian(size)), q.y = c.y + float(rng_.gaussian(size));
      q.u = float(rng_.gaussian(2)), q.v = float(rng_.gaussian(2));
    }
    active_ = true;
  }
  // Constant velocity: F = [[1,0,1,0],[0,1,0,1],[0,0,1,0],[0,0,0,1]], plus noise.
  const float s = float(param(kSpread));
  const double inject = param(kInject), at_heads = param(kAtHeads);
  const Circles* heads = ctx.try_get(kHeads);
  const bool near_heads = heads && !heads->items.empty() && at_heads > 0;
  for (auto& q : p_) {
    if (inject > 0 && rng_.uniform(0.0, 1.0) < inject) {
      if (near_heads && rng_.uniform(0.0, 1.0) < at_heads) {  // the clothes lie within a body size of a head
        const Circle& h = heads->items[size_t(rng_.uniform(0, int(heads->items.size())))];
        q.x = h.center.x + float(rng_.gaussian(size / 2)), q.y = h.center.y + float(rng_.gaussian(size / 2));
      } else {
        q.x = float(rng_.uniform(0.0, double(f.image.cols))), q.y = float(rng_.uniform(0.0, double(f.image.rows)));
      }
      q.u = q.v = 0;
      continue;
    }
    q.x += q.u + float(rng_.gaussian(s));
    q.y += q.v + float(rng_.gaussian(s));
    q.u += float(rng_.gaussian(1.0));
    q.v += float(rng_.gaussian(1.0));
  }
  // Likelihood: Gaussian of the BGR distance to the clothes colour; times, with a joint
  // model, how much more the colour is the shirt's than its surroundings' (capped at 1, so a
  // colour neither was seen in keeps the study's likelihood: a shirt now in sunlight).
  const double sigma = std::max(12.0, model.sigma_bgr);
  const cv::Scalar m = model.mean_bgr;
  const bool joint = param(kJoint) && joint_model(model.colours);
  // A place's 3x3 mean colour (one pixel of noise should not decide); false off the picture's inner part.
  auto mean_at = [&](cv::Point2f at, cv::Vec3d& acc) {
    const int x = cvRound(at.x), y = cvRound(at.y);
    if (x < 1 || y < 1 || x >= f.image.cols - 1 || y >= f.image.rows - 1) return false;
    acc = cv::Vec3d(0, 0, 0);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const cv::Vec3b q = f.image.at<cv::Vec3b>(y + dy, x + dx);
        acc += cv::Vec3d(q[0], q[1], q[2]);
      }
    acc /= 9.0;
    return true;
  };
  auto bgr_likelihood = [&](const cv::Vec3d& acc) {
    double e2 = 0;
    for (int c = 0; c < 3; ++c) e2 += (acc[c] - m[c]) * (acc[c] - m[c]);
    return std::exp(-e2 / (2 * sigma * sigma));
  };
  auto bytes = [](const cv::Vec3d& a) { return cv::Vec3b(cv::saturate_cast<uchar>(a[0]), cv::saturate_cast<uchar>(a[1]), cv::saturate_cast<uchar>(a[2])); };
  cv::Mat3b seen(int(p_.size()), 1, cv::Vec3b(0, 0, 0));  // each particle's mean colour, for the joint model
  for (size_t i = 0; i < p_.size(); ++i) {
    auto& q = p_[i];
    cv::Vec3d acc;
    if (!mean_at({q.x, q.y}, acc)) {
      q.w = 0;
      continue;
    }
    q.w = float(bgr_likelihood(acc));
    seen(int(i), 0) = bytes(acc);
  }
  if (joint && !p_.empty()) cv::cvtColor(seen, seen, cv::COLOR_BGR2HSV);  // all particles in one conversion
  float best = 0;
  for (size_t i = 0; i < p_.size(); ++i) {
    auto& q = p_[i];
    if (joint) q.w *= std::clamp(float(joint_at(model.colours, seen(int(i), 0))) / 128.f, 0.f, 1.f);  // clamp: any plugin's model
    if (!std::isfinite(q.w)) q.w = 0;  // a NaN model colour: no evidence, not NaN evidence
    best = std::max(best, q.w);
  }
  // Keep the likely ones; their spread is the body region.
  std::vector<Particle> kept;
  for (const auto& q : p_)
    if (q.w >= param(kKeep) * best && q.w > 0) kept.push_back(q);
  bool found = false;
  if (best >= param(kMinLikelihood) && kept.size() >= 5) {
    double sx = 0, sy = 0, sw = 0;
    for (const auto& q : kept) sx += q.x * q.w, sy += q.y * q.w, sw += q.w;
    const cv::Point2f c(float(sx / sw), float(sy / sw));
    double vx = 0, vy = 0;
    for (const auto& q : kept) vx += q.w * (q.x - c.x) * (q.x - c.x), vy += q.w * (q.y - c.y) * (q.y - c.y);
    const double spread = std::sqrt((vx + vy) / sw);
    const Circle* head = nullptr;
    // The heads it may confirm at: all, or those like the target's own.
    std::vector<Circle> like;
    if (heads)
      for (const auto& h : heads->items)
        if (same_head(f.image, h)) like.push_back(h);
    if (heads && spread < size) {
      double hd = param(kHeadDistance) * size;
      for (const auto& h : like)
        if (const double d = cv::norm(h.center - c); d < hd) hd = d, head = &h;
    }
    cv::Point2f at = c;
    // The kept particles within reach of a head: how many, their weight, its centre.
    const double reach = param(kHeadDistance) * size;
    struct Share { int n = 0; double w = 0, x = 0, y = 0; };
    auto share = [&](const Circle& h) {
      Share m;
      for (const auto& q : kept)
        if (cv::norm(cv::Point2f(q.x, q.y) - h.center) < reach) ++m.n, m.w += q.w, m.x += q.w * q.x, m.y += q.w * q.y;
      return m;
    };
    if (!head && heads && param(kAtHeadMass) > 0) {
      // The cloud split over clutter of the shirt's colour: the head with the largest share of
      // the mass within reach is the target (a likely colour alone is the floor's too).
      double best_mass = param(kAtHeadMass) * sw;
      for (const auto& h : like)
        if (const Share m = share(h); m.w > best_mass) best_mass = m.w, head = &h, at = cv::Point2f(float(m.x / m.w), float(m.y / m.w));
    }
    if (!head && heads && spread >= size && kept.size() >= p_.size() / 4 && param(kSpreadHeads)) {
      // The cloud keeps much of the picture (a quarter of it as likely as the best, spread wider
      // than a body): to this model the ground looks like the shirt, and its colour cannot place
      // the target. (A few stray particles are not that: on sim_follow course_sheet_10m_several,
      // 17 of 400 round a false head on the sheet took it.) The detector, which scores heads
      // against the target's own by now, can: a head with clothes-like particles around it (as
      // many within reach as an even cloud would put there, and as likely as those kept) is the
      // target — when it is the only one: two such heads are two people in its clothes.
      const double even = double(kept.size()) * CV_PI * reach * reach / double(f.image.total());
      // A rival is judged more loosely than the one taken (two kept particles round it): the
      // cloud drifts between same-clothes people, and the one it left for now is still there.
      int dressed = 0, rivals = 0;
      for (const auto& h : like) {
        const Share m = share(h);
        if (m.n >= 2) ++rivals;
        if (m.n < std::max(5.0, 0.5 * even) || m.w / m.n < 0.5 * (1 + param(kKeep)) * best) continue;
        if (++dressed == 1) head = &h, at = h.center;
      }
      if (dressed != 1 || rivals > 1) head = nullptr;
    }
    if (!head && heads && param(kDressedHeads)) {
      // The cloud sits on something of the shirt's colour with no head near it (clutter, the
      // floor), while the detector may have the target's head elsewhere: a head is looked at
      // itself. The clothes round it (three rings from 1.6 head radii to half a body) as likely as a
      // cloud that confirms: it is the target, when it is the only such head (two are two
      // people in his clothes) and every other head round which some of them show is none.
      // Every head's 48 ring samples weighed at once, their colours in one conversion (as the particles).
      constexpr int kRing = 48;
      const int samples = int(like.size()) * kRing;
      std::vector<double> w(size_t(samples), 0.0);
      cv::Mat3b colour(std::max(samples, 1), 1, cv::Vec3b(0, 0, 0));
      for (int i = 0; i < samples; ++i) {
        const Circle& h = like[size_t(i / kRing)];
        const double rings[3] = {1.6 * h.radius, 0.5 * (1.6 * h.radius + 0.5 * size), 0.5 * size};
        const double d = rings[i % kRing / 16], a = (i % 16) * CV_PI / 8;
        cv::Vec3d acc;
        if (!mean_at(h.center + cv::Point2f(float(d * std::cos(a)), float(d * std::sin(a))), acc)) continue;
        w[size_t(i)] = bgr_likelihood(acc);
        colour(i, 0) = bytes(acc);
      }
      if (joint && samples > 0) cv::cvtColor(colour, colour, cv::COLOR_BGR2HSV);
      for (int i = 0; i < samples; ++i) {
        if (joint) w[size_t(i)] *= std::clamp(double(joint_at(model.colours, colour(i, 0))) / 128.0, 0.0, 1.0);
        if (!std::isfinite(w[size_t(i)])) w[size_t(i)] = 0;
      }
      int dressed = 0, rivals = 0;
      const Circle* only = nullptr;
      const double want = 0.5 * (1 + param(kKeep));
      for (size_t j = 0; j < like.size(); ++j) {
        const auto first = w.begin() + long(j * kRing), best8 = first + 8;
        std::partial_sort(first, best8, first + kRing, std::greater<>());
        const double shirt = std::accumulate(first, best8, 0.0) / 8;  // the best sixth: one side of him
        if (shirt >= 0.5 * want) ++rivals;
        if (shirt >= want && ++dressed == 1) only = &like[j];
      }
      if (dressed == 1 && rivals == 1) head = only, at = only->center;
    }
    if (head) {
      t.present = true;
      t.missing = 0;
      t.head = *head;
      t.body = cv::RotatedRect(at, model.box.size, model.box.angle);
      found = true;
    }
  }
  // Resample (systematic) so the cloud follows the evidence; keep a floor of
  // spread so it can still find the target elsewhere.
  std::vector<Particle> next;
  next.reserve(size_t(n));
  double total = 0;
  for (const auto& q : p_) total += q.w + 1e-6;
  const double step = total / n;
  double u = rng_.uniform(0.0, step), acc = 0;
  size_t i = 0;
  for (int k = 0; k < n; ++k) {
    const double target = u + k * step;
    while (i + 1 < p_.size() && acc + p_[i].w + 1e-6 < target) acc += p_[i++].w + 1e-6;
    next.push_back(p_[i]);
  }
  p_.swap(next);
  if (found) active_ = false;
  ctx.emit(kOut, t);
}

}  // namespace skygraph::vision
