#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <skygraph/harness.hpp>

#include "camshift.hpp"
#include "colour.hpp"
#include "opencv_trackers.hpp"
#include "template_match.hpp"

namespace skygraph::trackers {
namespace {

TEST(TemplateMatch, SsdAndSadAreTheStudysFormulas) {
  // I = [[1 2 3] [4 5 6]], T = [[2 3]]: placements (0,0),(1,0),(0,1),(1,1).
  const cv::Mat I = (cv::Mat_<uchar>(2, 3) << 1, 2, 3, 4, 5, 6);
  const cv::Mat T = (cv::Mat_<uchar>(1, 2) << 2, 3);
  const cv::Mat ssd = ssd_map(I, T), sad = sad_map(I, T);
  ASSERT_EQ(ssd.size(), cv::Size(2, 2));
  // (1-2)^2+(2-3)^2 = 2, (2-2)^2+(3-3)^2 = 0, (4-2)^2+(5-3)^2 = 8, (5-2)^2+(6-3)^2 = 18
  EXPECT_FLOAT_EQ(ssd.at<float>(0, 0), 2);
  EXPECT_FLOAT_EQ(ssd.at<float>(0, 1), 0);
  EXPECT_FLOAT_EQ(ssd.at<float>(1, 0), 8);
  EXPECT_FLOAT_EQ(ssd.at<float>(1, 1), 18);
  // |1-2|+|2-3| = 2, 0, |4-2|+|5-3| = 4, |5-2|+|6-3| = 6
  EXPECT_FLOAT_EQ(sad.at<float>(0, 0), 2);
  EXPECT_FLOAT_EQ(sad.at<float>(0, 1), 0);
  EXPECT_FLOAT_EQ(sad.at<float>(1, 0), 4);
  EXPECT_FLOAT_EQ(sad.at<float>(1, 1), 6);
}

// A red shirt with a dark stripe on a textured grey floor, walking diagonally.
cv::Mat scene(cv::Point2f c) {
  cv::Mat img(240, 320, CV_8UC3);
  cv::RNG rng(7);  // the same floor every frame
  rng.fill(img, cv::RNG::UNIFORM, cv::Scalar::all(90), cv::Scalar::all(150));
  cv::GaussianBlur(img, img, {5, 5}, 1.5);
  cv::ellipse(img, c, {26, 13}, 0, 0, 360, cv::Scalar(40, 40, 200), cv::FILLED);
  cv::line(img, c + cv::Point2f(-20, 0), c + cv::Point2f(20, 0), cv::Scalar(20, 20, 60), 3);
  cv::circle(img, c + cv::Point2f(0, -4), 7, cv::Scalar(25, 25, 25), cv::FILLED);
  return img;
}

BodyRegion model_at(const cv::Mat& img, cv::Point2f c) {
  BodyRegion m;
  m.box = cv::RotatedRect(c, {56, 30}, 0);
  cv::Mat hsv, mask = cv::Mat::zeros(img.size(), CV_8U);
  cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
  cv::ellipse(mask, c, {24, 11}, 0, 0, 360, 255, cv::FILLED);
  m.channel = 0;
  m.histogram = vision::histogram(hsv, mask & vision::hue_mask(hsv), 0);
  return m;
}

template <class T>
double track_error(const std::string& params = "") {
  Harness<T> h(params);
  cv::Point2f c(80, 70);
  const cv::Mat first = scene(c);
  h.push(T::kFrame, Frame{first, 0, 0}).push(T::kInit, model_at(first, c)).tick();
  for (int i = 1; i <= 40; ++i) {
    c += cv::Point2f(3, 2);
    h.push(T::kFrame, Frame{scene(c), i, i / 30.0}).tick();
  }
  const BodyRegion* r = h.last(T::kRegion);
  return r ? cv::norm(r->box.center - c) : 1e9;
}

TEST(Trackers, EachFollowsAMovingTarget) {
  EXPECT_LT(track_error<TemplateMatch>("method: ssd"), 6);
  EXPECT_LT(track_error<TemplateMatch>("method: sad"), 6);
  EXPECT_LT(track_error<TemplateMatch>("method: ncc"), 6);
  EXPECT_LT(track_error<CamShiftTracker>(), 6);
  EXPECT_LT(track_error<KcfTracker>(), 6);
  EXPECT_LT(track_error<CsrtTracker>(), 6);
  EXPECT_LT(track_error<MilTracker>(), 6);
  EXPECT_LT(track_error<MosseTracker>(), 6);
}

TEST(Trackers, ATemplateThatNeverMovesIsLeftBehind) {
  // The test above can fail: a tracker that stays put is 100 px off by the end.
  Harness<TemplateMatch> h("search: 1.05");  // no room to search
  cv::Point2f c(80, 70);
  const cv::Mat first = scene(c);
  h.push(TemplateMatch::kFrame, Frame{first, 0, 0}).push(TemplateMatch::kInit, model_at(first, c)).tick();
  for (int i = 1; i <= 40; ++i) h.push(TemplateMatch::kFrame, Frame{scene(c += cv::Point2f(3, 2)), i, 0}).tick();
  EXPECT_GT(cv::norm(h.last(TemplateMatch::kRegion)->box.center - c), 50);
}

TEST(Trackers, RecentredOnTheChainsAnswerTheyRestartThere) {
  Harness<KcfTracker> h;
  const cv::Point2f a(80, 70), b(220, 160);
  h.push(KcfTracker::kFrame, Frame{scene(a), 0, 0}).push(KcfTracker::kInit, model_at(scene(a), a)).tick();
  Target t;
  t.present = true;
  t.body = cv::RotatedRect(b, {56, 30}, 0);
  // The target jumped (a redetection found it elsewhere): the tracker follows the chain.
  h.push(KcfTracker::kFrame, Frame{scene(b), 1, 0}).push(KcfTracker::kRecenter, t).tick();
  h.push(KcfTracker::kFrame, Frame{scene(b), 2, 0}).tick();
  EXPECT_LT(cv::norm(h.last(KcfTracker::kRegion)->box.center - b), 4);
}

}  // namespace
}  // namespace skygraph::trackers
