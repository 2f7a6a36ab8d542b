// A sink's text output file that cannot lose data silently: creating it, any write that
// fails (a full disk, a vanished folder) and closing it throw skygraph::Error naming the
// file and the reason, so a run never ends "ok" with rows missing.
//
//   void open(const RunInfo& run) override { csv_.open(run.output_file("targets.csv")); csv_ << "frame,x\n"; }
//   void process(Context& ctx) override { csv_ << f.index << ',' << x << '\n'; csv_.check(); }
//   void close() override { csv_.close(); }
#pragma once

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <string>

namespace skygraph {

class OutputFile {
 public:
  OutputFile() = default;
  explicit OutputFile(const std::filesystem::path& file) { open(file); }
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void open(const std::filesystem::path& file);  // truncates
  template <class T>
  OutputFile& operator<<(const T& v) {
    if (out_) errno = 0;  // so a failing flush leaves its own reason (no later syscall on a failed stream)
    out_ << v;
    return *this;
  }
  std::ostream& stream() { return out_; }
  // Throws if a write so far failed (the stream flushes its buffer as it fills).
  void check();
  // Flushes, closes, checks; does nothing when not open.
  void close();
  bool is_open() const { return out_.is_open(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  [[noreturn]] void fail(const std::string& what);
  std::ofstream out_;
  std::filesystem::path path_;
};

}  // namespace skygraph
