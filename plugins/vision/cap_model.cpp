#include "cap_model.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <skygraph/node.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "colour.hpp"

namespace skygraph::vision {

cv::Mat read_reference(const std::filesystem::path& file) {
  cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (img.empty()) throw Error(file.string() + ": not an image (or unreadable)");
  return img;
}

CapModel learn_cap_model(const std::vector<std::filesystem::path>& files) {
  std::vector<cv::Mat> images;
  for (const auto& p : files) images.push_back(read_reference(p));
  return learn_cap_model(images);
}

CapModel learn_cap_model(const std::vector<cv::Mat>& images) {
  if (images.empty()) throw Error("learn-cap: no reference images given");
  std::vector<cv::Mat> hsvs, masks;
  int saturated = 0, total = 0;
  for (const cv::Mat& img : images) {
    cv::Mat hsv;
    cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
    // The cap fills the middle of a reference image: learn from a central disc.
    cv::Mat centre = cv::Mat::zeros(img.size(), CV_8U);
    cv::circle(centre, {img.cols / 2, img.rows / 2}, int(0.4 * std::min(img.cols, img.rows)), 255, cv::FILLED);
    const cv::Mat sat = hue_mask(hsv) & centre;
    saturated += cv::countNonZero(sat);
    total += cv::countNonZero(centre);
    hsvs.push_back(hsv);
    masks.push_back(centre);
  }
  CapModel m;
  m.images = int(images.size());
  m.channel = saturated > total * 0.3 ? 0 : 2;  // a coloured cap by hue, else by brightness
  cv::Mat acc;
  for (size_t i = 0; i < hsvs.size(); ++i) {
    const cv::Mat mask = m.channel == 0 ? (hue_mask(hsvs[i]) & masks[i]) : masks[i];
    const cv::Mat h = histogram(hsvs[i], mask, m.channel);
    acc = acc.empty() ? h.clone() : acc + h;
  }
  cv::normalize(acc, m.histogram, 0, 255, cv::NORM_MINMAX);
  return m;
}

void save_cap_model(const CapModel& m, const std::filesystem::path& file) {
  cv::FileStorage fs(file.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  if (!fs.isOpened()) throw Error("cannot write cap model " + file.string());
  fs << "skygraph_cap_model" << 1 << "channel" << (m.channel == 0 ? "hue" : "value") << "images" << m.images
     << "histogram" << m.histogram;
}

CapModel load_cap_model(const std::filesystem::path& file) {
  const std::string f = file.string();
  if (!std::filesystem::is_regular_file(file)) throw Error("cap model '" + f + "' does not exist");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error("cap model '" + f + "' cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_cap_model(ss.str(), f);
}

// Read with yaml-cpp, not cv::FileStorage: OpenCV 4.6's reader loops forever or throws
// std::length_error on some damaged files (found by fuzzing), and yaml-cpp gives line numbers.
CapModel parse_cap_model(const std::string& text, const std::string& f) {
  // OpenCV writes a non-standard "%YAML:1.0" directive line: drop it, keep the line count.
  std::string yaml = text;
  if (yaml.rfind("%YAML:", 0) == 0) yaml.erase(0, std::min(yaml.find('\n'), yaml.size()));
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw Error(f + ":" + std::to_string(e.mark.line + 1) + ": not a cap model (cannot be parsed: " + e.msg + ")");
  }
  const auto fail = [&](const YAML::Node& n, const std::string& what) -> Error {
    const int line = n.Mark().line >= 0 ? n.Mark().line + 1 : 1;
    return Error(f + ":" + std::to_string(line) + ": " + what);
  };
  if (!root.IsMap() || !root["skygraph_cap_model"])
    throw fail(root, "not a cap model (no skygraph_cap_model key; make one with skygraph learn-cap)");
  CapModel m;
  const YAML::Node chn = root["channel"];
  const std::string ch = chn && chn.IsScalar() ? chn.Scalar() : "";
  if (ch != "hue" && ch != "value") throw fail(chn ? chn : root, "channel: must be hue or value, got '" + ch + "'");
  m.channel = ch == "hue" ? 0 : 2;
  const int bins = m.channel == 0 ? kHueBins : kValueBins;
  const YAML::Node hist = root["histogram"];
  const YAML::Node data = hist && hist.IsMap() ? hist["data"] : YAML::Node();
  const std::string expected = "histogram: expected " + std::to_string(bins) + " float bins for channel " + ch;
  if (!data || !data.IsSequence() || data.size() != std::size_t(bins)) throw fail(hist ? hist : root, expected);
  m.histogram = cv::Mat(bins, 1, CV_32F);
  for (int i = 0; i < bins; ++i) {
    float v = 0;
    if (!data[i].IsScalar() || !YAML::convert<float>::decode(data[i], v) || !std::isfinite(v) || v < 0)
      throw fail(data[i], "histogram: bin " + std::to_string(i) + " is negative or not a number");
    m.histogram.at<float>(i) = v;
  }
  if (const YAML::Node images = root["images"]; images && images.IsScalar()) YAML::convert<int>::decode(images, m.images);
  return m;
}

}  // namespace skygraph::vision
