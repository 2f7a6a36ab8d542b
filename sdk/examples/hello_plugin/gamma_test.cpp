#include <gtest/gtest.h>
#include <skygraph/harness.hpp>

#include "gamma.cpp"  // the node under test, compiled into the test

TEST(Gamma, DarkensMidtones) {
  sg::Harness<Gamma> h("gamma: 2.0");
  cv::Mat grey(4, 4, CV_8UC1, cv::Scalar(128));
  h.push(Gamma::kIn, sg::Frame{grey, 7}).tick();
  const sg::Frame* out = h.last(Gamma::kOut);
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(out->index, 7);
  EXPECT_EQ(out->image.at<uchar>(0, 0), 64);  // 255 * (128/255)^2
}
