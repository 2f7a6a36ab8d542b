// The study's prior learning: a cap's (or hat's) colour histogram learned from
// reference images, saved as YAML and used by vision.hough_head instead of black.
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace skygraph::vision {

struct CapModel {
  cv::Mat histogram;  // CV_32F, normalised to max 255
  int channel = 0;    // 0: hue (coloured cap), 2: brightness (grey/black/white cap)
  int images = 0;
};

// Learns from images in which the cap is the dominant saturated (or, failing
// that, the darkest/brightest) round region near the image centre.
// A reference image, or skygraph::Error naming the file.
cv::Mat read_reference(const std::filesystem::path& file);
CapModel learn_cap_model(const std::vector<cv::Mat>& images);
CapModel learn_cap_model(const std::vector<std::filesystem::path>& images);  // reads them first
void save_cap_model(const CapModel& m, const std::filesystem::path& file);
// Throws skygraph::Error naming the file for anything that is not a cap model.
CapModel load_cap_model(const std::filesystem::path& file);
// The same from the file's text; `name` stands for the file in messages.
CapModel parse_cap_model(const std::string& text, const std::string& name);

}  // namespace skygraph::vision
