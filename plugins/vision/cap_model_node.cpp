#include "cap_model_node.hpp"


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
}

void CapModelNode::process(Context& ctx) {
  const Frame* f = ctx.try_get(kFrame);
  if (!f) return ctx.end_of_stream();  // run alone (learn-cap): nothing to stream
  frames_.push_back(f->image);  // shared by reference, not copied
}

void CapModelNode::close() {
  if (done_) return;
  done_ = true;
  std::vector<cv::Mat> images = frames_;
  for (const auto& f : files_) images.push_back(read_reference(f));
  save_cap_model(learn_cap_model(images), out_);
}

}  // namespace skygraph::vision
