#include "particular_person.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "acm_clothes.hpp"
#include "colour.hpp"

namespace skygraph::vision {

namespace {
// What a person seen from above is made of, in an HSV patch: clothes plus dark (head-like)
// pixels, since the head sits in the middle of the shirt and would split it into two
// shoulder lobes. `opened` is that joined with a head disc (radius 0: none) and opened by
// `open_r`: components come from it; the axis only from `own`. The clothes are first closed
// by `close_r`: the bands of a striped or checked shirt are each thinner than the opening and
// would vanish in it, leaving no person, or the head alone, to label.
struct PersonMask {
  cv::Mat clothes, own, opened;
};
PersonMask person_mask(const cv::Mat& hsv, const BodyRegion& model, double band, cv::Point head, int head_r, double open_r,
                       double close_r, int dark_v) {
  PersonMask m;
  cv::Mat dark;
  cv::inRange(hsv, cv::Scalar(0, 0, 0), cv::Scalar(180, 255, dark_v), dark);
  m.clothes = clothes_pixels(hsv, model, band);
  if (const int r = cvRound(close_r); r >= 1) m.clothes = close_disc(m.clothes, r);
  m.own = m.clothes | dark;
  cv::Mat joined = m.own;
  if (head_r > 0) {
    joined = m.own.clone();
    cv::circle(joined, head, head_r, cv::Scalar(255), cv::FILLED);
  }
  m.opened = open_disc(joined, open_r);
  return m;
}
}  // namespace

void ParticularPerson::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  Target t = ctx.get(kTarget);
  BodyRegion model = ctx.get(kBody);  // a copy shares the pixels of its histograms
  t.pixel_aspect = model.pixel_aspect;
  if (!param(kContrast)) model.colours.release();
  const Target* last = ctx.try_get(kLast);
  const Prediction* pred = ctx.try_get(kPrediction);
  cv::Point2d ego(0, 0);
  if (const DroneState* s = ctx.try_get(kState)) {
    ego = ego_.step(*s, f.time_s, f.image.size());
    constexpr double kEgoSmoothing = 0.3;  // this frame's share: the drone's motion changes over several frames
    ego_rate_ = (1 - kEgoSmoothing) * ego_rate_ + kEgoSmoothing * ego;
  }
  const bool tracked = last && last->present;
  // A target the trackers lost right after it was seen may be merged with someone
  // in the same clothes: look, so the crossing is coasted rather than redetected.
  if (!t.present && !(tracked && pred && last->missing == 0)) return ctx.emit(kOut, t);
  // The prediction carries the target's motion: during a crossing the last position
  // alone lets a faster walker drag the reference with it.
  const cv::Point2f ref = tracked ? (pred ? pred->position : last->body.center) : t.body.center;
  const float size = std::max(model.box.size.width, model.box.size.height);
  // The head's offset is in pixels: it shrinks and grows with the person's image (a climb).
  if (has_offset_ && offset_size_ > 0 && size > 0) offset_ *= size / offset_size_;
  offset_size_ = size;
  const cv::Rect win = around(ref, size * float(param(kWindow)) / 2, size * float(param(kWindow)) / 2, f.image.size());
  if (win.area() == 0) return ctx.emit(kOut, t);
  cv::Mat hsv, small;
  const int sc = param(kScale);
  const float fs = float(sc);
  cv::resize(f.image(win), small, cv::Size(), 1.0 / sc, 1.0 / sc, cv::INTER_AREA);
  cv::cvtColor(small, hsv, cv::COLOR_BGR2HSV);
  const double torso = std::min(model.box.size.width, model.box.size.height) / sc;
  // With join_head the target's own head joins its shoulders whatever it looks like (a cap
  // is neither shirt nor dark hair).
  bool join = param(kJoinHead) == "true";
  if (param(kJoinHead) == "auto" && t.present && t.head.radius > 0) {
    // Is the target's head dark (then the dark mask already holds it)? Its middle tells.
    const cv::Rect hb = around(t.head.center, t.head.radius * 0.6f, t.head.radius * 0.6f, f.image.size());
    if (hb.area() > 0) {
      cv::Mat hh;
      cv::cvtColor(f.image(hb), hh, cv::COLOR_BGR2HSV);
      join = cv::mean(hh)[2] > param(kDarkV);
    }
  }
  join = join && t.present && t.head.radius > 0;
  const PersonMask pm = person_mask(hsv, model, param(kThClothes),
                                    cv::Point(cvRound((t.head.center.x - float(win.x)) / fs), cvRound((t.head.center.y - float(win.y)) / fs)),
                                    join ? cvRound(t.head.radius * 1.1 / fs) : 0, torso * 0.25, torso * param(kCloseGaps),
                                    param(kDarkV));
  cv::Mat labels, stats, cents;
  // 16-bit labels, 2.5x faster than 32-bit here, whenever they cannot run out: 8-connected
  // components are at most one per 2x2 pixels (a 1/2-scale window of 640x480 holds 19200).
  const int label_type = pm.opened.total() / 4 < 65535 ? CV_16U : CV_32S;
  const int n = cv::connectedComponentsWithStats(pm.opened, labels, stats, cents, 8, label_type);
  struct Cand { int label; cv::Point2f c; double d; };
  std::vector<Cand> cands;
  const double min_area = 0.25 * model.box.size.area() / (sc * sc);
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area || area > 4 * min_area / 0.25) continue;  // specks, and mats: not a person
    const cv::Point2f c(float(cents.at<double>(i, 0)) * fs + float(win.x), float(cents.at<double>(i, 1)) * fs + float(win.y));
    cands.push_back({i, c, cv::norm(c - ref)});
  }
  if (cands.empty()) {
    if (!t.present) return ctx.emit(kOut, t);
    // No component of a person's size: the shirt merged with something in its colour (a
    // gym mat) or broke up. Seen from above the body is under the head, where it was
    // relative to it, shoulders across that offset; the mean-shift window, free in the
    // merged blob, would slide off.
    if (has_offset_ && cv::norm(offset_) > 0.5f) {
      const float along = float(std::atan2(offset_.y, offset_.x) * 180 / CV_PI);
      const float across = float(image_angle_across(along, model.pixel_aspect));
      t.body = with_model_size(cv::RotatedRect(t.head.center - offset_, cv::Size2f(2, 1), across), model.box, model.pixel_aspect);
    } else if (cv::norm(t.head.center - t.body.center) > 0.5 * size) {
      t.body.center = t.head.center;
    }
    return ctx.emit(kOut, t);
  }
  std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.d < b.d; });
  Cand pick = cands[0];
  if (cands.size() > 1 && last && last->present && cands[1].d <= cands[0].d * (1 + param(kTie)) + 2) {
    // Near tie: the one whose displacement agrees with the target's last direction.
    const double a = last->direction_deg * CV_PI / 180;
    const cv::Point2f dir(float(std::cos(a)), float(-std::sin(a)));
    auto agree = [&](const Cand& c) {
      const cv::Point2f d = c.c - ref;
      const double len = cv::norm(d);
      return len < 1e-3 ? 1.0 : (d.x * dir.x + d.y * dir.y) / len;
    };
    if (agree(cands[1]) > agree(cands[0])) pick = cands[1];
  }
  // Two people in the same clothes touching make one component about twice the target's
  // usual size, whose centre is between them: until they part, the target is where it was
  // heading.
  // Clothes pixels only: the dark part of the mask also takes in shadows.
  const cv::Mat comp = (labels == pick.label);
  const double area = cv::countNonZero(pm.clothes & comp);
  // Once coasting, the merge holds until the component is nearly one person's size again: two
  // shirts overlapping more as the walkers pass make a smaller blob, not two people.
  const double merged_at = coasting_ > 0 ? 1 + 0.5 * (param(kMerge) - 1) : param(kMerge);
  // Far from the usual size for kRelearn frames in a row, coasted ones too, is the target's new
  // size (a new model, the shirt in sun after shade), not a crossing: crossings are shorter.
  const bool odd = area_ > 0 && learnt_ >= kSettle && (area < 0.75 * area_ || area > area_ / 0.75);
  odd_ = odd ? odd_ + 1 : 0;
  if (odd_ > kRelearn) area_ = 0, learnt_ = 0;
  if (tracked && pred && area_ > 0 && area > merged_at * area_ && coasting_ < param(kCoastMax)) {
    // Coast on the target's own (ground) motion: a drone that speeds up or turns while
    // following changes the target's image velocity, and the prediction would miss it.
    if (coasting_++ == 0) {
      ground_vel_ = pred->velocity + cv::Point2f(ego_rate_);
      coast_pos_ = last->body.center;
    }
    coast_pos_ += ground_vel_ - cv::Point2f(ego);
    t.missing = 0;
    // The heads stay apart longer than the shirts: a head tracker still where the
    // target's head should be places it better than the prediction alone.
    const cv::Point2f offset = offset_;
    const bool head_ok = t.present && cv::norm(t.head.center - (coast_pos_ + offset)) < param(kHeadGate) * size;
    // The coast itself stays on the motion: a head tracker pulled along by the other walker,
    // step by step inside the gate, would otherwise drag it off with him.
    const cv::Point2f c = head_ok ? t.head.center - offset : coast_pos_;
    t.body = cv::RotatedRect(c, last->body.size, last->body.angle);
    t.head.center = c + offset;
    t.present = true;
    return ctx.emit(kOut, t);
  }
  // The jump rule holds between consecutive frames with the target; after a loss
  // the reference is only a prediction.
  if (last && last->present && last->missing == 0 && pick.d > param(kMaxJump)) {  // that far in one frame: someone else
    t.present = false;
    return ctx.emit(kOut, t);
  }
  coasting_ = 0;
  if (!t.present) return ctx.emit(kOut, t);
  // Learn the usual size only from a whole person: one cut by the image border is smaller.
  const cv::Rect small_box(stats.at<int>(pick.label, cv::CC_STAT_LEFT), stats.at<int>(pick.label, cv::CC_STAT_TOP),
                           stats.at<int>(pick.label, cv::CC_STAT_WIDTH), stats.at<int>(pick.label, cv::CC_STAT_HEIGHT));
  const cv::Rect bb(small_box.x * sc + win.x, small_box.y * sc + win.y, small_box.width * sc, small_box.height * sc);
  const bool cut = !(bb.x > 1 && bb.y > 1 && bb.br().x < f.image.cols - 1 && bb.br().y < f.image.rows - 1);
  if (!cut) {
    // Learn the usual size from steady frames only: someone walking over the target hides part of
    // the shirt, and a usual size learned down with it made every later frame look like a merge.
    // The first kSettle frames are all taken (the first one may be half a person). A slow change
    // (a climb, the chain's scale settling) stays within the band frame by frame and is followed.
    if (area_ == 0) area_ = area;
    else if (!odd) area_ = 0.9 * area_ + 0.1 * area;
    learnt_ += !odd;
  }
  // The torso: clothes plus the target's head disc (the head lies on the shirt and would
  // leave a hole in it). Dark pixels elsewhere (legs, shadows, a manhole walked over) are
  // not torso, and an elliptical kernel of the torso's size keeps the arms out: both swing
  // with the stride and turned the shoulder line with them.
  auto torso_in = [&](const cv::Mat& clothes, const cv::Mat& component, cv::Point origin, double torso_px) {
    cv::Mat m = clothes.clone();
    cv::circle(m, cv::Point(cvRound(t.head.center.x), cvRound(t.head.center.y)) - origin, cvRound(t.head.radius),
               cv::Scalar(255), cv::FILLED);
    m &= component;
    const cv::RotatedRect start = shoulder_box(m, torso_px);
    return start.size.area() > 0 ? torso_pose(m, with_model_size(start, model.box, model.pixel_aspect)) : start;
  };
  const bool kernel = param(kTorsoKernel) && t.head.radius > 0;
  cv::RotatedRect box;
  if (sc == 1) {
    box = kernel ? torso_in(pm.clothes, comp, win.tl(), torso)
                 : shoulder_box(open_disc(comp & pm.own, torso * param(kAxisOpen)), torso);
    box.center += cv::Point2f(float(win.x), float(win.y));
  } else {
    // Labelled at 1/scale (fast); the torso needs the full-resolution pixels: the
    // component, scaled back up, selects them within its own box.
    const cv::Rect full_box = (bb - win.tl()) & cv::Rect(0, 0, win.width, win.height);
    cv::Mat up, hsv_full;
    cv::resize(comp(small_box), up, full_box.size(), 0, 0, cv::INTER_NEAREST);
    cv::cvtColor(f.image(win)(full_box), hsv_full, cv::COLOR_BGR2HSV);
    const cv::Point origin = win.tl() + full_box.tl();
    if (kernel) {
      box = torso_in(clothes_pixels(hsv_full, model, param(kThClothes)), up, origin, torso * sc);
    } else {
      // The head joins the opening (a cap must not cut thin shoulder lobes away).
      const PersonMask full = person_mask(hsv_full, model, param(kThClothes),
                                          cv::Point(cvRound(t.head.center.x), cvRound(t.head.center.y)) - origin,
                                          join ? cvRound(t.head.radius) : 0, torso * sc * 0.25,
                                          torso * sc * param(kCloseGaps), param(kDarkV));
      box = shoulder_box(open_disc(full.opened & full.own & up, torso * sc * param(kAxisOpen)), torso * sc);
    }
    box.center += cv::Point2f(origin);
  }
  if (box.size.area() > 0 && cut && has_offset_) {
    // Cut by the image border, the component's moments sit inside the picture, off the body's
    // middle (by half a body at low altitude). The head, smaller, is still whole: the body is
    // where it usually is from the head; the visible part still shows the shoulder line's turn.
    t.body = with_model_size(box, model.box, model.pixel_aspect);
    t.body.center = t.head.center - offset_;
  } else if (box.size.area() > 0) {
    t.body = with_model_size(box, model.box, model.pixel_aspect);
    // Seen from above the head sits on the shoulders. When head and body part, one of them
    // was pulled onto someone else (a same-clothes walker crossing merges the two shirts
    // into one component; heads stay apart): keep the one that moved least since the last
    // frame and put the other back on it.
    // Only a whole body (not cut by the border) teaches where the head sits on it, and it sits
    // near the shoulders' middle: an offset learned beyond head_reach is a head tracker that
    // slid off, step by step, onto the shirt or the floor.
    const float reach = float(param(kHeadReach) * size);
    auto bounded = [&](cv::Point2f o) { const float n = float(cv::norm(o)); return n > reach ? o * (reach / n) : o; };
    if (!has_offset_ && !cut) offset_ = bounded(t.head.center - t.body.center), has_offset_ = true;
    if (has_offset_) {
      const double gap = cv::norm(t.head.center - t.body.center - offset_);
      if (gap > param(kHeadBody) * size || cv::norm(t.head.center - t.body.center) > reach) {
        const bool trust_head = last && last->present &&
                                cv::norm(t.head.center - last->head.center) < cv::norm(t.body.center - last->body.center) &&
                                cv::norm(t.head.center - t.body.center) <= reach;
        if (trust_head)
          t.body.center = t.head.center - offset_;
        else
          t.head.center = t.body.center + offset_;
      } else {
        offset_ = bounded(0.9f * offset_ + 0.1f * (t.head.center - t.body.center));
      }
    }
  }
  ctx.emit(kOut, t);
}

}  // namespace skygraph::vision
