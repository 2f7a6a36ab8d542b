#pragma once

#include <skygraph/skygraph.hpp>

#include <fstream>

namespace skygraph::util {

// Forwards its input packet untouched (zero copy): the unit of engine overhead.
class Passthrough : public Node {
 public:
  static constexpr Input<Frame> kIn{"in", "any frame"};
  static constexpr Output<Frame> kOut{"out", "the same packet"};
  static NodeSpec spec() {
    return skygraph::spec("util.passthrough", Kind::utility, "Forwards frames unchanged (no copy)", kIn, kOut);
  }
  void process(Context& ctx) override { ctx.emit(kOut, ctx.packet(kIn)); }
};

// The darkest large blob as the target: threshold, label, centroid. A baseline
// detector for synthetic data, not the study's Hough method.
class DarkBlob : public Node {
 public:
  static constexpr Input<Frame> kFrame{"frame", "BGR image"};
  static constexpr Output<Target> kTarget{"target", "centroid and equivalent radius of the largest dark blob"};
  static constexpr Param<int> kThreshold{"threshold", 60, "grey level below which a pixel is dark", range(0, 255)};
  static constexpr Param<int> kMinArea{"min_area", 30, "smallest blob that counts (px)", at_least(1)};
  static NodeSpec spec() {
    return skygraph::spec("util.dark_blob", Kind::detector, "Largest dark blob: threshold + connected components",
                          kFrame, kTarget, kThreshold, kMinArea);
  }
  void process(Context& ctx) override;

 private:
  int missing_ = 0;
};

// Scores a Target against ground truth per frame and writes track_error.csv;
// prints the summary at close.
class TrackError : public Node {
 public:
  static constexpr OptionalInput<Target> kTarget{"target", "the tracker's answer (absent = nothing found)"};
  static constexpr Input<GroundTruth> kTruth{"truth", "where the target really is"};
  static constexpr Param<std::string> kFile{"file", "track_error.csv", "output CSV (relative to --out)"};
  static NodeSpec spec() {
    return skygraph::spec("util.track_error", Kind::sink, "Per-frame position error against ground truth, as CSV",
                          kTarget, kTruth, kFile);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override;

 private:
  OutputFile csv_;
  std::string path_;
  std::int64_t frames_ = 0, found_ = 0, hits_ = 0;
  double sum_err_ = 0, max_err_ = 0;
};

}  // namespace skygraph::util
