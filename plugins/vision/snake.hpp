// A greedy active contour (Williams & Shah): each point moves, within a small
// neighbourhood, to where E = alpha*continuity + beta*curvature - gamma*|grad I|
// (+ a weak shrink pressure) is lowest, until almost no point moves.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace skygraph::vision {

struct SnakeParams {
  double alpha = 0.6;   // continuity (even spacing, |v_s|^2)
  double beta = 0.5;    // curvature (|v_ss|^2)
  double gamma = 1.2;   // image energy weight (-|grad I|)
  double shrink = 0.25; // pressure towards the centre across flat regions
  int radius = 2;       // neighbourhood half-size searched per step
  int max_iterations = 200;
  double stop_fraction = 0.02;  // stop when fewer points than this moved
};

// `edges` is a CV_32F edge-strength image (any scale); returns the converged contour.
std::vector<cv::Point2f> greedy_snake(const cv::Mat& edges, std::vector<cv::Point2f> contour, const SnakeParams& p);

// The snake's image energy from a mask (CV_8U, 255 = the region): the gradient magnitude of
// the mask smoothed by a Gaussian of `sigma` px, so the edge pulls from a few pixels away.
cv::Mat edge_strength(const cv::Mat& mask, double sigma = 2.0);

// n points on an ellipse (for initialisation).
std::vector<cv::Point2f> ellipse_points(cv::Point2f c, float ax, float ay, float angle_deg, int n);

}  // namespace skygraph::vision
