#include "h264.hpp"

#include <opencv2/imgproc.hpp>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/frame.h>
}

#include <stdexcept>

namespace skygraph::ardrone {

namespace {
// RBSP bit writer with Exp-Golomb codes.
struct Bits {
  std::vector<std::uint8_t> out;
  std::uint32_t acc = 0;
  int n = 0;
  void u(std::uint32_t v, int bits) {
    for (int i = bits - 1; i >= 0; --i) {
      acc = (acc << 1) | ((v >> i) & 1);
      if (++n == 8) out.push_back(std::uint8_t(acc)), acc = 0, n = 0;
    }
  }
  void ue(std::uint32_t v) {
    const std::uint32_t x = v + 1;
    int len = 0;
    while ((x >> len) > 1) ++len;
    u(0, len);
    u(x, len + 1);
  }
  void se(std::int32_t v) { ue(v > 0 ? std::uint32_t(2 * v - 1) : std::uint32_t(-2 * v)); }
  void align_zero() {
    while (n) u(0, 1);
  }
  void trailing() {
    u(1, 1);
    align_zero();
  }
};

// Start code + NAL header + RBSP with emulation prevention (00 00 0x -> 00 00 03 0x).
void nal(std::vector<std::uint8_t>& dst, int ref_idc, int type, const std::vector<std::uint8_t>& rbsp) {
  dst.insert(dst.end(), {0, 0, 0, 1, std::uint8_t((ref_idc << 5) | type)});
  int zeros = 0;
  for (auto b : rbsp) {
    if (zeros >= 2 && b <= 3) dst.push_back(3), zeros = 0;
    dst.push_back(b);
    zeros = b == 0 ? zeros + 1 : 0;
  }
}
}  // namespace

PcmEncoder::PcmEncoder(int width, int height) : w_(width), h_(height), mb_w_((width + 15) / 16), mb_h_((height + 15) / 16) {
  Bits s;
  s.u(66, 8);    // profile_idc: Baseline
  s.u(0xC0, 8);  // constraint_set0/1: Constrained Baseline
  s.u(30, 8);    // level 3.0
  s.ue(0);       // seq_parameter_set_id
  s.ue(0);       // log2_max_frame_num_minus4 -> 16 frame numbers
  s.ue(2);       // pic_order_cnt_type 2: output order = decoding order
  s.ue(1);       // max_num_ref_frames
  s.u(0, 1);     // gaps_in_frame_num_value_allowed_flag
  s.ue(mb_w_ - 1);
  s.ue(mb_h_ - 1);
  s.u(1, 1);  // frame_mbs_only_flag
  s.u(1, 1);  // direct_8x8_inference_flag
  const int crop_bottom = (mb_h_ * 16 - h_) / 2, crop_right = (mb_w_ * 16 - w_) / 2;  // 4:2:0 crop units
  s.u(crop_bottom || crop_right ? 1 : 0, 1);
  if (crop_bottom || crop_right) s.ue(0), s.ue(crop_right), s.ue(0), s.ue(crop_bottom);
  s.u(0, 1);  // vui_parameters_present_flag
  s.trailing();
  nal(sps_, 3, 7, s.out);
  Bits p;
  p.ue(0), p.ue(0);  // pps id, sps id
  p.u(0, 1);         // CAVLC
  p.u(0, 1);         // bottom_field_pic_order_in_frame_present_flag
  p.ue(0);           // one slice group
  p.ue(0), p.ue(0);  // num_ref_idx_l0/l1_default_active_minus1
  p.u(0, 1), p.u(0, 2);  // no weighted prediction
  p.se(0), p.se(0), p.se(0);  // pic_init_qp/qs, chroma_qp_index_offset
  p.u(1, 1);  // deblocking_filter_control_present_flag
  p.u(0, 1);  // constrained_intra_pred_flag
  p.u(0, 1);  // redundant_pic_cnt_present_flag
  p.trailing();
  nal(pps_, 3, 8, p.out);
}

std::vector<std::uint8_t> PcmEncoder::idr(const cv::Mat& bgr) {
  cv::Mat img, yuv;
  cv::resize(bgr, img, cv::Size(w_, h_), 0, 0, cv::INTER_AREA);
  cv::copyMakeBorder(img, img, 0, mb_h_ * 16 - h_, 0, mb_w_ * 16 - w_, cv::BORDER_REPLICATE);
  cv::cvtColor(img, yuv, cv::COLOR_BGR2YUV_I420);  // Y plane, then U, then V
  const int W = mb_w_ * 16, H = mb_h_ * 16;
  const std::uint8_t* Y = yuv.ptr<std::uint8_t>(0);
  const std::uint8_t* U = Y + W * H;
  const std::uint8_t* V = U + (W / 2) * (H / 2);
  frame_num_ = 0;
  Bits s;
  s.ue(0);  // first_mb_in_slice
  s.ue(7);  // slice_type: I, every slice of the picture
  s.ue(0);  // pps id
  s.u(0, 4);  // frame_num
  s.ue(std::uint32_t(idr_id_++ & 0xFFFF));  // idr_pic_id
  s.u(0, 1), s.u(0, 1);  // dec_ref_pic_marking: no_output_of_prior_pics, long_term_reference
  s.se(0);  // slice_qp_delta
  s.ue(1);  // disable_deblocking_filter_idc: raw samples must stay raw
  s.out.reserve(size_t(W) * H * 3 / 2 + size_t(mb_w_ * mb_h_) * 4 + 64);
  auto sample = [](std::uint8_t v) { return std::uint32_t(v ? v : 1); };  // keep 0 out of PCM data
  for (int my = 0; my < mb_h_; ++my)
    for (int mx = 0; mx < mb_w_; ++mx) {
      s.ue(25);  // mb_type I_PCM
      s.align_zero();
      for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) s.u(sample(Y[(my * 16 + y) * W + mx * 16 + x]), 8);
      for (const std::uint8_t* C : {U, V})
        for (int y = 0; y < 8; ++y)
          for (int x = 0; x < 8; ++x) s.u(sample(C[(my * 8 + y) * (W / 2) + mx * 8 + x]), 8);
    }
  s.trailing();
  std::vector<std::uint8_t> au = sps_;
  au.insert(au.end(), pps_.begin(), pps_.end());
  nal(au, 3, 5, s.out);
  return au;
}

std::vector<std::uint8_t> PcmEncoder::repeat() {
  frame_num_ = (frame_num_ + 1) % 16;
  Bits s;
  s.ue(0);
  s.ue(5);  // slice_type: P
  s.ue(0);
  s.u(std::uint32_t(frame_num_), 4);
  s.u(0, 1);  // num_ref_idx_active_override_flag
  s.u(0, 1);  // ref_pic_list_modification_flag_l0
  s.u(0, 1);  // adaptive_ref_pic_marking_mode_flag
  s.se(0);
  s.ue(1);
  s.ue(std::uint32_t(mb_w_ * mb_h_));  // mb_skip_run: the whole picture
  s.trailing();
  std::vector<std::uint8_t> au;
  nal(au, 2, 1, s.out);
  return au;
}

struct Decoder::Impl {
  AVCodecContext* ctx = nullptr;
  AVPacket* pkt = nullptr;
  AVFrame* frame = nullptr;
};

Decoder::Decoder() : impl_(std::make_unique<Impl>()) {
  const AVCodec* codec = avcodec_find_decoder(AV_CODEC_ID_H264);
  if (!codec) throw std::runtime_error("libavcodec has no H.264 decoder");
  impl_->ctx = avcodec_alloc_context3(codec);
  impl_->ctx->flags |= AV_CODEC_FLAG_LOW_DELAY;
  impl_->ctx->thread_count = 1;
  if (avcodec_open2(impl_->ctx, codec, nullptr) < 0) throw std::runtime_error("cannot open the H.264 decoder");
  impl_->pkt = av_packet_alloc();
  impl_->frame = av_frame_alloc();
}

Decoder::~Decoder() {
  av_frame_free(&impl_->frame);
  av_packet_free(&impl_->pkt);
  avcodec_free_context(&impl_->ctx);
}

cv::Mat Decoder::decode(std::span<const std::uint8_t> au) {
  if (au.empty()) return {};
  // libavcodec may read up to AV_INPUT_BUFFER_PADDING_SIZE past the end: copy with padding.
  std::vector<std::uint8_t> buf(au.size() + AV_INPUT_BUFFER_PADDING_SIZE, 0);
  std::copy(au.begin(), au.end(), buf.begin());
  impl_->pkt->data = buf.data();
  impl_->pkt->size = int(au.size());
  if (avcodec_send_packet(impl_->ctx, impl_->pkt) < 0) {
    ++errors_;
    return {};
  }
  cv::Mat out;
  while (avcodec_receive_frame(impl_->ctx, impl_->frame) == 0) {
    const AVFrame* f = impl_->frame;
    if (f->format != AV_PIX_FMT_YUV420P && f->format != AV_PIX_FMT_YUVJ420P) {
      ++errors_;
      continue;
    }
    // Gather the three planes into one I420 buffer for OpenCV's converter.
    cv::Mat i420(f->height * 3 / 2, f->width, CV_8UC1);
    for (int y = 0; y < f->height; ++y) std::memcpy(i420.ptr(y), f->data[0] + y * f->linesize[0], size_t(f->width));
    std::uint8_t* u = i420.ptr(f->height);
    const int cw = f->width / 2, ch = f->height / 2;
    for (int y = 0; y < ch; ++y) std::memcpy(u + y * cw, f->data[1] + y * f->linesize[1], size_t(cw));
    std::uint8_t* v = u + cw * ch;
    for (int y = 0; y < ch; ++y) std::memcpy(v + y * cw, f->data[2] + y * f->linesize[2], size_t(cw));
    cv::cvtColor(i420, out, cv::COLOR_YUV2BGR_I420);
  }
  impl_->pkt->data = nullptr;
  impl_->pkt->size = 0;
  return out;
}

}  // namespace skygraph::ardrone
