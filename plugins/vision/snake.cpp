#include "snake.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace skygraph::vision {

cv::Mat edge_strength(const cv::Mat& mask, double sigma) {
  cv::Mat f, gx, gy, mag;
  mask.convertTo(f, CV_32F);
  cv::GaussianBlur(f, f, cv::Size(0, 0), sigma);
  cv::Sobel(f, gx, CV_32F, 1, 0);
  cv::Sobel(f, gy, CV_32F, 0, 1);
  cv::magnitude(gx, gy, mag);
  return mag;
}

std::vector<cv::Point2f> ellipse_points(cv::Point2f c, float ax, float ay, float angle_deg, int n) {
  std::vector<cv::Point2f> pts;
  const double a = angle_deg * CV_PI / 180;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * CV_PI * i / n;
    const double x = ax * std::cos(t), y = ay * std::sin(t);
    pts.emplace_back(float(c.x + x * std::cos(a) - y * std::sin(a)), float(c.y + x * std::sin(a) + y * std::cos(a)));
  }
  return pts;
}

std::vector<cv::Point2f> greedy_snake(const cv::Mat& edges, std::vector<cv::Point2f> v, const SnakeParams& p) {
  CV_Assert(edges.type() == CV_32F);
  const int n = int(v.size());
  if (n < 5) return v;
  double emax = 0;
  cv::minMaxLoc(edges, nullptr, &emax);
  if (emax <= 0) emax = 1;
  const int R = p.radius, K = 2 * R + 1;
  std::vector<double> ec(size_t(K * K)), ek(size_t(K * K)), ei(size_t(K * K)), es(size_t(K * K));
  for (int it = 0; it < p.max_iterations; ++it) {
    double perimeter = 0;
    cv::Point2f centre(0, 0);
    for (int i = 0; i < n; ++i) {
      perimeter += cv::norm(v[size_t(i)] - v[size_t((i + 1) % n)]);
      centre += v[size_t(i)];
    }
    centre *= 1.0f / float(n);
    const double mean_d = perimeter / n;
    int moved = 0;
    for (int i = 0; i < n; ++i) {
      const cv::Point2f prev = v[size_t((i + n - 1) % n)], next = v[size_t((i + 1) % n)], cur = v[size_t(i)];
      double cmax = 1e-9, kmax = 1e-9, imin = 1e18, imax = -1e18;
      const double d0 = cv::norm(cur - centre);
      for (int dy = -R; dy <= R; ++dy)
        for (int dx = -R; dx <= R; ++dx) {
          const size_t k = size_t((dy + R) * K + dx + R);
          const cv::Point2f q(cur.x + float(dx), cur.y + float(dy));
          const int qx = std::clamp(cvRound(q.x), 0, edges.cols - 1), qy = std::clamp(cvRound(q.y), 0, edges.rows - 1);
          ec[k] = std::pow(mean_d - cv::norm(q - prev), 2);
          const cv::Point2f c2 = prev - 2 * q + next;
          ek[k] = double(c2.x) * c2.x + double(c2.y) * c2.y;
          ei[k] = -edges.at<float>(qy, qx) / emax;
          es[k] = cv::norm(q - centre) - d0;  // > 0: moving outwards
          cmax = std::max(cmax, ec[k]), kmax = std::max(kmax, ek[k]);
          imin = std::min(imin, ei[k]), imax = std::max(imax, ei[k]);
        }
      // Each term normalised to [0, 1] over the neighbourhood, as Williams & Shah do.
      const double irange = std::max(imax - imin, 0.05);
      size_t best = size_t(R * K + R);
      double ebest = 1e18;
      for (size_t k = 0; k < ec.size(); ++k) {
        const double e = p.alpha * ec[k] / cmax + p.beta * ek[k] / kmax + p.gamma * (ei[k] - imin) / irange +
                         p.shrink * es[k] / (R * 1.4142);
        if (e < ebest) ebest = e, best = k;
      }
      const int bx = int(best % size_t(K)) - R, by = int(best / size_t(K)) - R;
      if (bx || by) {
        v[size_t(i)] = cv::Point2f(cur.x + float(bx), cur.y + float(by));
        ++moved;
      }
    }
    if (moved < std::max(1.0, p.stop_fraction * n)) break;
  }
  return v;
}

}  // namespace skygraph::vision
