#include "working_size.hpp"

#include <opencv2/imgproc.hpp>

namespace skygraph::vision {

void WorkingSize::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  const int width = param(kWidth);
  const bool keep = width == 0 || f.image.empty() || f.image.cols == width || (f.image.cols < width && !param(kEnlarge));
  if (keep) return ctx.emit(kOut, ctx.packet(kFrame));
  const double s = double(width) / f.image.cols;
  Frame out{cv::Mat(), f.index, f.time_s};
  cv::resize(f.image, out.image, cv::Size(width, std::max(1, cvRound(f.image.rows * s))), 0, 0,
             s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  ctx.emit(kOut, std::move(out));
}

namespace {
void scale(Circle& c, float s) { c.center *= s, c.radius *= s; }
void scale(cv::RotatedRect& r, float s) { r.center *= s, r.size.width *= s, r.size.height *= s; }
void scale(Target& t, float s) { scale(t.head, s), scale(t.body, s); }
void scale(Prediction& p, float s) { p.position *= s, p.velocity *= s; }
void scale(Circles& cs, float s) {
  for (auto& c : cs.items) scale(c, s);
}
void scale(BodyRegion& b, float s) {
  scale(b.box, s);
  for (auto& p : b.contour) p *= s;
}

// Copies the packet (the chain keeps its own for the next tick) and scales the copy.
template <class In, class Out>
void forward(Context& ctx, const In& in, const Out& out, float s) {
  const auto* v = ctx.try_get(in);
  if (!v) return;
  if (s == 1) return ctx.emit(out, ctx.packet(in));
  auto copy = *v;
  scale(copy, s);
  ctx.emit(out, std::move(copy));
}
}  // namespace

void ToPicture::process(Context& ctx) {
  const cv::Mat& picture = ctx.get(kPicture).image;
  const cv::Mat& work = ctx.get(kWork).image;
  const float s = work.cols > 0 && picture.cols > 0 ? float(picture.cols) / float(work.cols) : 1.0f;
  forward(ctx, kTargetIn, kTarget, s);
  forward(ctx, kPredictionIn, kPrediction, s);
  forward(ctx, kHeadsIn, kHeads, s);
  forward(ctx, kClothesIn, kClothes, s);
  forward(ctx, kHeadTrackIn, kHeadTrack, s);
  forward(ctx, kBodyTrackIn, kBodyTrack, s);
  forward(ctx, kExistIn, kExist, s);
  forward(ctx, kPersonIn, kPerson, s);
  forward(ctx, kRedetectIn, kRedetect, s);
}

}  // namespace skygraph::vision
