// The chain's working picture and the way back to the camera's pixels.
#include <gtest/gtest.h>

#include <skygraph/harness.hpp>

#include "working_size.hpp"

namespace skygraph::vision {
namespace {

Frame picture(int w, int h, std::int64_t index = 7, double time_s = 0.25) { return Frame{cv::Mat(h, w, CV_8UC3, cv::Scalar(1, 2, 3)), index, time_s}; }

TEST(WorkingSize, ScalesAnyPictureToOneWidthKeepingItsShapeIndexAndTime) {
  for (auto [w, h, ow, oh] : {std::array{320, 240, 640, 480}, {1280, 720, 640, 360}, {720, 576, 640, 512}}) {
    Harness<WorkingSize> n("{ enlarge: true }");
    n.push(WorkingSize::kFrame, picture(w, h)).tick();
    const Frame* out = n.last(WorkingSize::kOut);
    ASSERT_TRUE(out) << w << "x" << h;
    EXPECT_EQ(out->image.size(), cv::Size(ow, oh)) << w << "x" << h;
    EXPECT_EQ(out->index, 7);
    EXPECT_EQ(out->time_s, 0.25);
  }
}

TEST(WorkingSize, APictureNoWiderIsForwardedNotCopied) {
  for (auto [params, w] : {std::pair{"", 640}, {"", 320}, {"{ width: 0 }", 1280}}) {
    Harness<WorkingSize> n(params);
    const Frame f = picture(w, w * 9 / 16);
    n.push(WorkingSize::kFrame, f).tick();
    ASSERT_TRUE(n.last(WorkingSize::kOut));
    EXPECT_EQ(n.last(WorkingSize::kOut)->image.data, f.image.data) << params;
  }
}

TEST(ToPicture, TakesEveryAnswerBackToThePicturesPixels) {
  Harness<ToPicture> n;
  Target t;
  t.present = true, t.head = {{100, 50}, 10, 0.9f}, t.body = cv::RotatedRect({120, 60}, {80, 40}, 30), t.direction_deg = 45;
  Prediction p{{200, 100}, 45, {4, -2}, false};
  BodyRegion b;
  b.box = cv::RotatedRect({300, 200}, {60, 30}, -10), b.contour = {{280, 190}, {320, 210}};
  n.push(ToPicture::kPicture, picture(320, 240)).push(ToPicture::kWork, picture(640, 480));
  n.push(ToPicture::kTargetIn, t).push(ToPicture::kPredictionIn, p).push(ToPicture::kClothesIn, b);
  n.push(ToPicture::kHeadsIn, Circles{{t.head}, 0.75});
  n.tick();
  const Target* to = n.last(ToPicture::kTarget);
  ASSERT_TRUE(to);
  EXPECT_EQ(to->head.center, cv::Point2f(50, 25));
  EXPECT_EQ(to->head.radius, 5);
  EXPECT_EQ(to->head.score, 0.9f);  // scores, angles and directions are not pixels
  EXPECT_EQ(to->body.center, cv::Point2f(60, 30));
  EXPECT_EQ(to->body.size, cv::Size2f(40, 20));
  EXPECT_EQ(to->body.angle, 30);
  EXPECT_EQ(to->direction_deg, 45);
  ASSERT_TRUE(n.last(ToPicture::kPrediction));
  EXPECT_EQ(n.last(ToPicture::kPrediction)->position, cv::Point2f(100, 50));
  EXPECT_EQ(n.last(ToPicture::kPrediction)->velocity, cv::Point2f(2, -1));  // px per frame, too
  ASSERT_TRUE(n.last(ToPicture::kClothes));
  EXPECT_EQ(n.last(ToPicture::kClothes)->contour[1], cv::Point2f(160, 105));
  ASSERT_TRUE(n.last(ToPicture::kHeads));
  EXPECT_EQ(n.last(ToPicture::kHeads)->items[0].radius, 5);
  EXPECT_EQ(n.last(ToPicture::kHeads)->pixel_aspect, 0.75);
  // What the chain did not say this tick is not said.
  EXPECT_FALSE(n.last(ToPicture::kExist));
  EXPECT_FALSE(n.last(ToPicture::kHeadTrack));
}

TEST(ToPicture, AtTheSameSizeForwardsThePacketsThemselves) {
  Harness<ToPicture> n;
  Target t;
  t.present = true, t.head = {{100, 50}, 10, 1};
  n.push(ToPicture::kPicture, picture(640, 360)).push(ToPicture::kWork, picture(640, 360)).push(ToPicture::kPersonIn, t).tick();
  ASSERT_TRUE(n.last(ToPicture::kPerson));
  EXPECT_EQ(n.last(ToPicture::kPerson)->head.center, cv::Point2f(100, 50));
}

}  // namespace
}  // namespace skygraph::vision
