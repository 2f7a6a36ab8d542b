#include "cap_model.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <skygraph/node.hpp>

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
  cv::FileStorage fs;
  try {
    if (!fs.open(f, cv::FileStorage::READ)) throw Error("");
  } catch (const cv::Exception&) {
    throw Error(f + ": not a cap model (not OpenCV YAML; make one with skygraph learn-cap)");
  } catch (const Error&) {
    throw Error(f + ": not a cap model (cannot be parsed; make one with skygraph learn-cap)");
  }
  if (fs["skygraph_cap_model"].empty()) throw Error(f + ": not a cap model (no skygraph_cap_model key)");
  CapModel m;
  const std::string ch = fs["channel"].empty() ? "" : std::string(fs["channel"]);
  if (ch != "hue" && ch != "value") throw Error(f + ": channel: must be hue or value, got '" + ch + "'");
  m.channel = ch == "hue" ? 0 : 2;
  fs["histogram"] >> m.histogram;
  const int bins = m.channel == 0 ? kHueBins : kValueBins;
  if (m.histogram.type() != CV_32F || m.histogram.total() != size_t(bins))
    throw Error(f + ": histogram: expected " + std::to_string(bins) + " float bins for channel " + ch);
  m.histogram = m.histogram.reshape(1, bins);
  if (!fs["images"].empty()) m.images = int(fs["images"]);
  return m;
}

}  // namespace skygraph::vision
