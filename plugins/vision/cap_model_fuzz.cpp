// Fuzz target: a cap-model file's text → a model with the right histogram, or a skygraph::Error
// naming the file; OpenCV's own parse errors must not escape as anything else.
#include <cstdint>
#include <string>

#include <skygraph/node.hpp>

#include "cap_model.hpp"

using namespace skygraph::vision;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const CapModel m = parse_cap_model(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
    if (m.histogram.empty() || m.histogram.type() != CV_32F) __builtin_trap();
  } catch (const skygraph::Error&) {
  }
  return 0;
}
