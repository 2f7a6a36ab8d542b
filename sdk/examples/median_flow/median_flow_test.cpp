// The out-of-tree tracker tested with the SDK's harness, as an in-tree one is.
#include <gtest/gtest.h>
#include <skygraph/harness.hpp>

#include "median_flow.cpp"  // the node under test, compiled into the test

namespace {
// A textured patch (a checked shirt) on a plain floor at `at`.
cv::Mat scene(cv::Point at) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(90, 120, 110));
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 30; ++x)
      img.at<cv::Vec3b>(at.y - 20 + y, at.x - 15 + x) = ((x / 6 + y / 6) % 2) ? cv::Vec3b(30, 30, 200) : cv::Vec3b(230, 230, 230);
  return img;
}
sg::BodyRegion model_at(cv::Point at) {
  sg::BodyRegion m;
  m.box = cv::RotatedRect(cv::Point2f(at), cv::Size2f(30, 40), 0);
  return m;
}
}  // namespace

TEST(MedianFlow, FollowsATexturedPatch) {
  sg::Harness<MedianFlow> h;
  cv::Point at(100, 120);
  h.push(MedianFlow::kFrame, sg::Frame{scene(at), 0}).push(MedianFlow::kInit, model_at(at)).tick();
  for (int i = 1; i <= 30; ++i) {
    at += cv::Point(3, 1);
    h.push(MedianFlow::kFrame, sg::Frame{scene(at), i}).tick();
  }
  const sg::BodyRegion* r = h.last(MedianFlow::kRegion);
  ASSERT_NE(r, nullptr);
  EXPECT_LT(cv::norm(r->box.center - cv::Point2f(at)), 3) << r->box.center;
  EXPECT_NEAR(r->box.size.width, 30, 1);  // the model's size: BoxTracker keeps it
}

TEST(MedianFlow, StaysWhereTheTextureWentAway) {
  sg::Harness<MedianFlow> h;
  const cv::Point at(100, 120);
  h.push(MedianFlow::kFrame, sg::Frame{scene(at), 0}).push(MedianFlow::kInit, model_at(at)).tick();
  const cv::Mat empty(240, 320, CV_8UC3, cv::Scalar(90, 120, 110));
  for (int i = 1; i <= 5; ++i) h.push(MedianFlow::kFrame, sg::Frame{empty, i}).tick();
  const sg::BodyRegion* r = h.last(MedianFlow::kRegion);
  ASSERT_NE(r, nullptr);  // reported while lost (vision.existence decides), not sent off anywhere
  EXPECT_LT(cv::norm(r->box.center - cv::Point2f(at)), 1) << r->box.center;
}

TEST(MedianFlow, KeepsTheTrackerContract) {
  const sg::NodeSpec s = MedianFlow::spec();
  ASSERT_EQ(s.contracts.size(), 1u);
  EXPECT_EQ(s.contracts[0].name, "tracker");
  EXPECT_EQ(s.contract_violation(), "");
}
