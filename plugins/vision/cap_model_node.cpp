#include "cap_model_node.hpp"

#include <opencv2/imgcodecs.hpp>

#include <sstream>

namespace skygraph::vision {

void CapModelNode::open(const RunInfo& run) {
  std::stringstream ss(param(kImages));
  std::string item;
  while (std::getline(ss, item, ';'))
    if (!item.empty()) files_.push_back(run.input_file(item));
  for (const auto& f : files_)
    if (!std::filesystem::is_regular_file(f)) throw Error("reference image '" + f.string() + "' does not exist");
  out_ = run.output_file(param(kOut));
  tmp_ = std::filesystem::temp_directory_path() / ("skygraph_cap_" + std::to_string(::getpid()));
}

void CapModelNode::process(Context& ctx) {
  const Frame* f = ctx.try_get(kFrame);
  if (!f) return ctx.end_of_stream();  // run alone (learn-cap): nothing to stream
  std::filesystem::create_directories(tmp_);
  const auto p = tmp_ / ("frame" + std::to_string(frames_++) + ".png");
  cv::imwrite(p.string(), f->image);
  files_.push_back(p);
}

void CapModelNode::close() {
  if (done_) return;
  done_ = true;
  const CapModel m = learn_cap_model(files_);
  save_cap_model(m, out_);
  std::filesystem::remove_all(tmp_);
}

}  // namespace skygraph::vision
