#include "rtp.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
}

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace skygraph::mavlink {

struct H264Encoder::Impl {
  AVCodecContext* ctx = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* pkt = nullptr;
  std::int64_t pts = 0;
};

H264Encoder::H264Encoder(int width, int height, int fps, int gop) : impl_(std::make_unique<Impl>()) {
  av_log_set_level(AV_LOG_ERROR);  // libx264's per-stream statistics are not our log
  // libx264 when libavcodec has it (Debian's does); any H.264 encoder otherwise.
  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  if (!codec) codec = avcodec_find_encoder(AV_CODEC_ID_H264);
  if (!codec) throw std::runtime_error("libavcodec has no H.264 encoder (libx264)");
  AVCodecContext* c = impl_->ctx = avcodec_alloc_context3(codec);
  c->width = width & ~1, c->height = height & ~1;
  c->time_base = AVRational{1, fps};
  c->framerate = AVRational{fps, 1};
  c->gop_size = gop;
  c->max_b_frames = 0;  // no reordering: each picture leaves as it is made
  c->pix_fmt = AV_PIX_FMT_YUV420P;
  c->thread_count = 1;
  av_opt_set(c->priv_data, "preset", "ultrafast", 0);
  av_opt_set(c->priv_data, "tune", "zerolatency", 0);
  av_opt_set(c->priv_data, "profile", "baseline", 0);
  av_opt_set(c->priv_data, "crf", "20", 0);
  if (avcodec_open2(c, codec, nullptr) < 0) throw std::runtime_error(std::string("cannot open the H.264 encoder ") + codec->name);
  impl_->frame = av_frame_alloc();
  impl_->frame->format = c->pix_fmt, impl_->frame->width = c->width, impl_->frame->height = c->height;
  if (av_frame_get_buffer(impl_->frame, 0) < 0) throw std::runtime_error("cannot allocate an encoder frame");
  impl_->pkt = av_packet_alloc();
}

H264Encoder::~H264Encoder() {
  av_packet_free(&impl_->pkt);
  av_frame_free(&impl_->frame);
  avcodec_free_context(&impl_->ctx);
}

std::vector<std::uint8_t> H264Encoder::encode(const cv::Mat& bgr) {
  AVCodecContext* c = impl_->ctx;
  AVFrame* f = impl_->frame;
  cv::Mat img = bgr;
  if (img.cols != c->width || img.rows != c->height) cv::resize(bgr, img, cv::Size(c->width, c->height));
  cv::Mat i420;
  cv::cvtColor(img, i420, cv::COLOR_BGR2YUV_I420);
  if (av_frame_make_writable(f) < 0) throw std::runtime_error("encoder frame not writable");
  const int w = c->width, h = c->height;
  for (int y = 0; y < h; ++y) std::memcpy(f->data[0] + y * f->linesize[0], i420.ptr(y), size_t(w));
  const std::uint8_t* u = i420.ptr(h);
  const std::uint8_t* v = u + (w / 2) * (h / 2);
  for (int y = 0; y < h / 2; ++y) {
    std::memcpy(f->data[1] + y * f->linesize[1], u + y * (w / 2), size_t(w / 2));
    std::memcpy(f->data[2] + y * f->linesize[2], v + y * (w / 2), size_t(w / 2));
  }
  f->pts = impl_->pts++;
  std::vector<std::uint8_t> out;
  if (avcodec_send_frame(c, f) < 0) return out;
  while (avcodec_receive_packet(c, impl_->pkt) == 0) {
    out.insert(out.end(), impl_->pkt->data, impl_->pkt->data + impl_->pkt->size);
    av_packet_unref(impl_->pkt);
  }
  return out;
}

namespace {
// NAL units of an Annex B stream (without their start codes).
std::vector<std::span<const std::uint8_t>> nal_units(std::span<const std::uint8_t> s) {
  std::vector<std::span<const std::uint8_t>> out;
  std::size_t i = 0, start = std::string::npos;
  while (i + 2 < s.size()) {
    if (s[i] == 0 && s[i + 1] == 0 && s[i + 2] == 1) {
      if (start != std::string::npos) {
        std::size_t end = i;
        while (end > start && s[end - 1] == 0) --end;  // a 4-byte start code's leading zero
        if (end > start) out.push_back(s.subspan(start, end - start));
      }
      i += 3, start = i;
    } else {
      ++i;
    }
  }
  if (start != std::string::npos && start < s.size()) out.push_back(s.subspan(start));
  return out;
}
constexpr std::uint8_t kStartCode[4] = {0, 0, 0, 1};
}  // namespace

std::vector<std::vector<std::uint8_t>> RtpPacketizer::packets(std::span<const std::uint8_t> annex_b, double t) {
  const std::uint32_t ts = std::uint32_t(std::llround(t * 90000) & 0xFFFFFFFF);
  std::vector<std::vector<std::uint8_t>> out;
  auto header = [&](bool marker) {
    std::vector<std::uint8_t> p(12);
    p[0] = 0x80, p[1] = std::uint8_t((marker ? 0x80 : 0) | 96);  // version 2, dynamic payload type 96
    p[2] = std::uint8_t(seq_ >> 8), p[3] = std::uint8_t(seq_);
    ++seq_;
    for (int k = 0; k < 4; ++k) p[4 + size_t(k)] = std::uint8_t(ts >> (24 - 8 * k)), p[8 + size_t(k)] = std::uint8_t(ssrc_ >> (24 - 8 * k));
    return p;
  };
  const auto nals = nal_units(annex_b);
  for (std::size_t n = 0; n < nals.size(); ++n) {
    const auto nal = nals[n];
    const bool last = n + 1 == nals.size();
    if (nal.size() <= mtu_) {  // single NAL unit packet
      auto p = header(last);
      p.insert(p.end(), nal.begin(), nal.end());
      out.push_back(std::move(p));
      continue;
    }
    // FU-A: the NAL header's F/NRI bits in the indicator, its type in the FU header.
    const std::uint8_t indicator = std::uint8_t((nal[0] & 0xE0) | 28), type = nal[0] & 0x1F;
    for (std::size_t at = 1; at < nal.size();) {
      const std::size_t take = std::min(mtu_ - 2, nal.size() - at);
      const bool first = at == 1, end = at + take == nal.size();
      auto p = header(last && end);
      p.push_back(indicator);
      p.push_back(std::uint8_t((first ? 0x80 : 0) | (end ? 0x40 : 0) | type));
      p.insert(p.end(), nal.begin() + std::ptrdiff_t(at), nal.begin() + std::ptrdiff_t(at + take));
      out.push_back(std::move(p));
      at += take;
    }
  }
  return out;
}

void RtpDepacketizer::finish() {
  if (have_ && !broken_ && !au_.empty()) ready_.push_back(std::move(au_));
  else if (have_) ++lost_;
  au_.clear(), have_ = false, broken_ = false, in_fu_ = false;
  while (ready_.size() > 8) ready_.pop_front(), ++lost_;  // a reader that fell behind gets the newest
}

void RtpDepacketizer::feed(std::span<const std::uint8_t> d) {
  if (d.size() < 13 || (d[0] >> 6) != 2) return void(++bad_);
  const bool padding = d[0] & 0x20, extension = d[0] & 0x10;
  std::size_t at = 12 + 4 * std::size_t(d[0] & 0x0F);  // CSRCs
  if (extension) {
    if (d.size() < at + 4) return void(++bad_);
    at += 4 + 4 * std::size_t(d[at + 2] << 8 | d[at + 3]);
  }
  std::size_t end = d.size();
  if (padding) end = d[end - 1] <= end ? end - d[end - 1] : 0;
  if (at >= end) return void(++bad_);
  const bool marker = d[1] & 0x80;
  const std::uint16_t seq = std::uint16_t(d[2] << 8 | d[3]);
  const std::uint32_t ts = std::uint32_t(d[4]) << 24 | std::uint32_t(d[5]) << 16 | std::uint32_t(d[6]) << 8 | d[7];
  // A missing packet belongs to the picture being put together (its middle or its end) or, when
  // that one ended or this packet starts another, possibly to the start of this one: both go.
  const bool gap = seen_ && seq != seq_;
  if (gap && have_) broken_ = true;
  if (have_ && ts != ts_) finish();  // the previous picture's marker never came: it ends here
  seq_ = std::uint16_t(seq + 1), seen_ = true;
  if (!have_) have_ = true, ts_ = ts, broken_ = gap;
  const auto payload = d.subspan(at, end - at);
  const std::uint8_t type = payload[0] & 0x1F;
  if (type >= 1 && type <= 23) {
    au_.insert(au_.end(), kStartCode, kStartCode + 4);
    au_.insert(au_.end(), payload.begin(), payload.end());
  } else if (type == 24) {  // STAP-A: 16-bit sizes, then NAL units
    for (std::size_t i = 1; i + 2 <= payload.size();) {
      const std::size_t n = std::size_t(payload[i] << 8 | payload[i + 1]);
      i += 2;
      if (n == 0 || i + n > payload.size()) {
        broken_ = true;
        break;
      }
      au_.insert(au_.end(), kStartCode, kStartCode + 4);
      au_.insert(au_.end(), payload.begin() + std::ptrdiff_t(i), payload.begin() + std::ptrdiff_t(i + n));
      i += n;
    }
  } else if (type == 28 && payload.size() >= 2) {  // FU-A
    const bool start = payload[1] & 0x80;
    if (start) {
      au_.insert(au_.end(), kStartCode, kStartCode + 4);
      au_.push_back(std::uint8_t((payload[0] & 0xE0) | (payload[1] & 0x1F)));
      in_fu_ = true;
    } else if (!in_fu_) {
      broken_ = true;  // a fragment without its start
    }
    au_.insert(au_.end(), payload.begin() + 2, payload.end());
    if (payload[1] & 0x40) in_fu_ = false;
  } else {
    ++bad_;  // STAP-B, MTAP, FU-B: not sent by the companion encoders (gstreamer rtph264pay) either
  }
  if (marker) finish();
}

std::optional<std::vector<std::uint8_t>> RtpDepacketizer::next() {
  if (ready_.empty()) return std::nullopt;
  auto au = std::move(ready_.front());
  ready_.pop_front();
  return au;
}

}  // namespace skygraph::mavlink
