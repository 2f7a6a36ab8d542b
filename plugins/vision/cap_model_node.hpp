#pragma once

#include <skygraph/skygraph.hpp>

#include "cap_model.hpp"

namespace skygraph::vision {

// Learns a cap model from reference images (param) and/or frames (input) and
// writes it at close; `skygraph learn-cap` runs this node alone.
class CapModelNode : public Node {
 public:
  static constexpr OptionalInput<Frame> kFrame{"frame", "reference frames (the cap filling the middle)"};
  static constexpr Param<std::string> kImages{"images", "", "reference image files, separated by ';'"};
  static constexpr Param<std::string> kOut{"out", "cap.yaml", "model file to write (relative to --out)"};
  static NodeSpec spec() {
    return skygraph::spec("vision.cap_model", Kind::sink, "Learns a cap/hat colour model (the study's prior learning)",
                          kFrame, kImages, kOut);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override;

 private:
  std::vector<std::filesystem::path> files_;
  std::vector<cv::Mat> frames_;
  std::filesystem::path out_;
  bool done_ = false;
};

}  // namespace skygraph::vision
