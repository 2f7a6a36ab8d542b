// io.display: the overlay in a window (OpenCV's highgui). Every highgui call happens in this
// node's process()/close(), so on one thread (the node's), which is what the Qt backend needs.
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <csignal>

#include "io_nodes.hpp"

namespace skygraph::io {

void Display::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  if (f.image.empty() || quit_) return;
  const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::steady_clock::now().time_since_epoch()).count();
  if (last_ns_ > 0 && now > last_ns_) {
    const double inst = 1e9 / double(now - last_ns_);
    fps_ = fps_ > 0 ? 0.9 * fps_ + 0.1 * inst : inst;  // smoothed: a number one can read
  }
  last_ns_ = now;
  // Latency: from the source's emission of the picture the target was found in, to now.
  const Packet& p = ctx.has(kTarget) ? ctx.packet(kTarget) : ctx.packet(kFrame);
  char extra[96];
  if (p.origin_ns() > 0) std::snprintf(extra, sizeof extra, "%.1f fps  %.1f ms", fps_, (now - p.origin_ns()) / 1e6);
  else std::snprintf(extra, sizeof extra, "%.1f fps", fps_);
  cv::Mat img = f.image.clone();
  draw_overlay(img, f.index, ctx.try_get(kTarget), ctx.try_get(kPrediction), ctx.try_get(kCommand), extra);
  if (param(kScale) != 1.0) cv::resize(img, img, {}, param(kScale), param(kScale), cv::INTER_LINEAR);
  const std::string title = param(kTitle);
  if (!open_) cv::namedWindow(title, cv::WINDOW_AUTOSIZE), open_ = true;
  cv::imshow(title, img);
  const int key = cv::waitKey(1);
  const bool closed = cv::getWindowProperty(title, cv::WND_PROP_VISIBLE) < 1;
  if (key == 'q' || key == 'Q' || key == 27 || closed) {
    quit_ = true;
    std::raise(SIGINT);  // the run's own Ctrl-C path: every node closes, outputs are flushed
  }
}

void Display::close() {
  if (!open_) return;
  cv::destroyWindow(param(kTitle));
  cv::waitKey(1);
  open_ = false;
}

}  // namespace skygraph::io
