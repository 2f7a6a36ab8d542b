// H.264 for the AR.Drone video path.
//
// PcmEncoder: a Constrained Baseline writer with no codec library (PROTOCOL.md §7.9):
// IDR pictures made of I_PCM macroblocks (raw YUV 4:2:0), P pictures that skip every
// macroblock (repeat the last picture in a few bytes). The SPS mirrors the drone's:
// 640x368 coded, cropped to 360, pic_order_cnt_type 2. libavcodec decodes it.
//
// Decoder: libavcodec's h264 fed one PaVE payload (= one access unit) per packet, low
// delay, no libavformat probing (that costs seconds of start-up).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace skygraph::ardrone {

class PcmEncoder {
 public:
  explicit PcmEncoder(int width = 640, int height = 360);
  // SPS + PPS + an IDR slice of `bgr` (resized to width x height, padded to 16).
  std::vector<std::uint8_t> idr(const cv::Mat& bgr);
  // A P slice with every macroblock skipped.
  std::vector<std::uint8_t> repeat();
  int sps_bytes() const { return int(sps_.size()); }
  int pps_bytes() const { return int(pps_.size()); }
  int coded_height() const { return mb_h_ * 16; }

 private:
  int w_, h_, mb_w_, mb_h_;
  std::vector<std::uint8_t> sps_, pps_;
  int frame_num_ = 0, idr_id_ = 0;
};

class Decoder {
 public:
  Decoder();
  ~Decoder();
  Decoder(const Decoder&) = delete;
  Decoder& operator=(const Decoder&) = delete;
  // Decode one access unit; the BGR picture, or empty (no picture yet, or undecodable).
  cv::Mat decode(std::span<const std::uint8_t> access_unit);
  std::uint64_t errors() const { return errors_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t errors_ = 0;
};

}  // namespace skygraph::ardrone
