// pave_check FILE: a raw AR.Drone video stream (PaVE + H.264, as a client received it from
// TCP 5555) parsed and decoded with our code. Prints the counts; exit 0 only when there are
// at least MIN frames (default 10), every one decodes and no resync was needed.
#include <fstream>
#include <iostream>
#include <iterator>

#include "h264.hpp"
#include "pave.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: pave_check FILE [MIN]\n";
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  if (!in) {
    std::cerr << "pave_check: cannot read " << argv[1] << "\n";
    return 2;
  }
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
  skygraph::ardrone::PaveParser parser;
  parser.feed(bytes);
  skygraph::ardrone::Decoder dec;
  int frames = 0, pictures = 0;
  while (auto f = parser.next()) {
    ++frames;
    pictures += !dec.decode(f->payload).empty();
  }
  const int min = argc > 2 ? std::atoi(argv[2]) : 10;
  std::cout << "pave_check: " << bytes.size() << " bytes, " << frames << " PaVE frames, " << pictures << " decoded, "
            << parser.resyncs() << " resyncs\n";
  return frames >= min && pictures == frames && parser.resyncs() == 0 ? 0 : 1;
}
