// A vehicle's camera as companion set-ups run it, apart from the autopilot: pictures encoded as
// H.264 and sent as RTP to HOST:PORT (what gstreamer's rtph264pay | udpsink does), for SECONDS.
// The node-mavlink vehicle test pairs it with node playing the autopilot.
//   rtp_camera PORT SECONDS
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "rtp.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: rtp_camera PORT SECONDS\n");
    return 2;
  }
  const int port = std::atoi(argv[1]);
  const double seconds = std::atof(argv[2]);
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET, to.sin_port = htons(std::uint16_t(port)), to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  skygraph::mavlink::H264Encoder enc(640, 480, 30);
  skygraph::mavlink::RtpPacketizer rtp;
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(70, 110, 90));  // an empty floor: nobody to follow
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0;; ++i) {
    const double t = i / 30.0;
    if (t > seconds) break;
    std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(t)));
    cv::Mat f = img.clone();
    cv::putText(f, std::to_string(i), {20, 460}, cv::FONT_HERSHEY_SIMPLEX, 1.0, {200, 200, 200}, 2);
    for (const auto& p : rtp.packets(enc.encode(f), t))
      ::sendto(fd, p.data(), p.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
  ::close(fd);
  return 0;
}
