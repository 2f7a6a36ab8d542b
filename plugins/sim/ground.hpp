// Procedural, seeded ground of any extent, generated in 4 m chunks on demand.
// Every feature is placed in world coordinates from a hash of (seed, cell), so a
// chunk looks the same whichever order it is visited in, and features continue
// across chunk borders.
#pragma once

#include <opencv2/core.hpp>

#include <list>
#include <map>

#include "scenario.hpp"

namespace skygraph::sim {

class GroundTexture {
 public:
  static constexpr double kPxPerM = 200;  // texture resolution
  static constexpr double kChunkM = 4;

  GroundTexture(Ground kind, std::uint64_t seed);
  // A photo as the floor, `width_m` wide and centred on the origin, tiled with mirrored
  // copies so it never ends.
  GroundTexture(cv::Mat photo, double width_m);

  // Renders the ground into `img` (its size and type CV_8UC3 are kept) through
  // `img_from_world`, the affine map from world metres to image pixels.
  void render(cv::Mat& img, const cv::Matx23d& img_from_world);

  // Recolours the floor: hue rotation (OpenCV units) and saturation gain, applied to every chunk.
  void set_tint(double hue_shift, double saturation) { tint_hue_ = hue_shift, tint_sat_ = saturation; }

  // The texture of one chunk (cached): world [cx*4, cx*4+4) x [cy*4, cy*4+4).
  const cv::Mat& chunk(int cx, int cy);

 private:
  void paint(cv::Mat& tex, int cx, int cy) const;
  void paint_simple(cv::Mat& tex, int cx, int cy) const;
  void paint_cluttered(cv::Mat& tex, int cx, int cy) const;
  void paint_outdoors(cv::Mat& tex, int cx, int cy) const;
  void paint_photo(cv::Mat& tex, int cx, int cy) const;

  Ground kind_;
  double tint_hue_ = 0, tint_sat_ = 1;
  std::uint64_t seed_;
  cv::Mat photo_;
  double photo_px_per_m_ = 0;
  std::map<std::pair<int, int>, std::list<std::pair<std::pair<int, int>, cv::Mat>>::iterator> index_;
  std::list<std::pair<std::pair<int, int>, cv::Mat>> lru_;
  cv::Mat canvas_;
};

std::uint64_t hash64(std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0, std::uint64_t d = 0);
double hash01(std::uint64_t h);  // [0, 1)

}  // namespace skygraph::sim
