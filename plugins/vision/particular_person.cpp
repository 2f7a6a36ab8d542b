#include "particular_person.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "acm_clothes.hpp"
#include "colour.hpp"

namespace skygraph::vision {

void ParticularPerson::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  Target t = ctx.get(kTarget);
  const BodyRegion& model = ctx.get(kBody);
  const Target* last = ctx.try_get(kLast);
  if (!t.present) return ctx.emit(kOut, t);
  const cv::Point2f ref = (last && last->present) ? last->body.center : t.body.center;
  const float size = std::max(model.box.size.width, model.box.size.height);
  const cv::Rect win = around(ref, size * float(param(kWindow)) / 2, size * float(param(kWindow)) / 2, f.image.size());
  if (win.area() == 0) return ctx.emit(kOut, t);
  cv::Mat hsv, mask, small;
  const int sc = param(kScale);
  const float fs = float(sc);
  cv::resize(f.image(win), small, cv::Size(), 1.0 / sc, 1.0 / sc, cv::INTER_AREA);
  cv::cvtColor(small, hsv, cv::COLOR_BGR2HSV);
  const double torso = std::min(model.box.size.width, model.box.size.height) / sc;
  // Clothes plus dark (head-like) pixels: seen from above the head sits in the middle of
  // the shirt and would split it into two shoulder lobes.
  cv::Mat dark;
  cv::inRange(hsv, cv::Scalar(0, 0, 0), cv::Scalar(180, 255, 70), dark);
  mask = open_disc(hue_band(hsv, model.model_value, param(kThClothes)) | dark, torso * 0.25);
  cv::Mat labels, stats, cents;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, cents, 8, CV_32S);
  struct Cand { int label; cv::Point2f c; double d; };
  std::vector<Cand> cands;
  const double min_area = 0.25 * model.box.size.area() / (sc * sc);
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area || area > 4 * min_area / 0.25) continue;  // specks, and mats: not a person
    const cv::Point2f c(float(cents.at<double>(i, 0)) * fs + float(win.x), float(cents.at<double>(i, 1)) * fs + float(win.y));
    cands.push_back({i, c, cv::norm(c - ref)});
  }
  // Seen from above the body is under the head: a body window that slid off the head
  // (onto a mat in the same colour) is put back under it.
  auto under_head = [&](Target& x) {
    if (cv::norm(x.head.center - x.body.center) > 0.5 * size) x.body.center = x.head.center;
  };
  if (cands.empty()) {
    under_head(t);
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
  // The jump rule holds between consecutive frames with the target; after a loss
  // the reference is only a prediction.
  if (last && last->present && last->missing == 0 && pick.d > param(kMaxJump)) {  // that far in one frame: someone else
    t.present = false;
    return ctx.emit(kOut, t);
  }
  const cv::Mat comp = (labels == pick.label);
  cv::RotatedRect box = shoulder_box(open_disc(comp, torso * param(kAxisOpen)), torso);
  if (box.size.area() > 0) {
    box.center = box.center * fs + cv::Point2f(float(win.x), float(win.y));
    // The head tracker is usually right when the body tracker lags; move the head with
    // the correction only if it would not sit on the corrected body.
    if (cv::norm(t.head.center - box.center) > 0.5 * std::max(model.box.size.width, model.box.size.height))
      t.head.center += box.center - t.body.center;
    t.body = with_model_size(box, model.box);
  }
  ctx.emit(kOut, t);
}

}  // namespace skygraph::vision
