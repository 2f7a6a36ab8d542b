// A third-party plugin: everything it needs comes from the installed SDK.
#include <skygraph/skygraph.hpp>

#include <opencv2/core.hpp>

#include <cmath>

namespace sg = skygraph;

// Gamma correction through a lookup table: brightens shadows (gamma < 1) or
// darkens them (gamma > 1) before a detector sees the frame.
class Gamma : public sg::Node {
 public:
  static constexpr sg::Input<sg::Frame> kIn{"in", "BGR or grey frame"};
  static constexpr sg::Output<sg::Frame> kOut{"out", "gamma-corrected frame"};
  static constexpr sg::Param<double> kGamma{"gamma", 1.0, "output = input^gamma (normalised)", sg::range(0.1, 10)};
  static sg::NodeSpec spec() {
    return sg::spec("hello.gamma", sg::Kind::utility, "Gamma correction by lookup table", kIn, kOut, kGamma);
  }

  void open(const sg::RunInfo&) override {
    lut_.create(1, 256, CV_8U);
    for (int i = 0; i < 256; ++i) lut_.at<uchar>(i) = cv::saturate_cast<uchar>(255.0 * std::pow(i / 255.0, param(kGamma)));
  }
  void process(sg::Context& ctx) override {
    const sg::Frame& f = ctx.get(kIn);
    cv::Mat out;
    cv::LUT(f.image, lut_, out);
    ctx.emit(kOut, sg::Frame{out, f.index, f.time_s});
  }

 private:
  cv::Mat lut_;
};

SKYGRAPH_PLUGIN(Gamma)
