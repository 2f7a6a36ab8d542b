#include "skygraph/output_file.hpp"

#include <cerrno>
#include <cstring>

#include "skygraph/node.hpp"

namespace skygraph {

void OutputFile::open(const std::filesystem::path& file) {
  close();
  path_ = file;
  errno = 0;
  out_.open(file, std::ios::out | std::ios::trunc);
  if (!out_) fail("cannot create");
}

void OutputFile::check() {
  if (out_.is_open() && !out_) fail("write failed");
}

void OutputFile::close() {
  if (!out_.is_open()) return;
  errno = 0;
  out_.flush();
  const bool flushed = bool(out_);
  out_.close();
  if (!flushed || !out_) fail("write failed");
}

void OutputFile::fail(const std::string& what) {
  const int e = errno;
  out_.close();
  out_.clear();
  throw Error(path_.string() + ": " + what + (e ? std::string(": ") + std::strerror(e) : std::string()));
}

}  // namespace skygraph
