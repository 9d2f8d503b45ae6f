#pragma once
// Progress of a long run: a line redrawn in place on a terminal, a plain log line every few
// seconds otherwise (CI logs, files). Never affects results.
#include <chrono>
#include <cstdio>
#include <string>

namespace sphfdem {

class Progress {
 public:
  // end_time in s; stream is where to write (stderr by default); quiet disables output.
  Progress(double end_time, std::FILE* stream, bool quiet);
  void update(long step, double time, double dt);
  void finish(long step, double time);
  double elapsed_s() const;

 private:
  std::string line(long step, double time, double dt) const;
  double end_time_;
  std::FILE* stream_;
  bool quiet_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_;
  double interval_s_;
};

}  // namespace sphfdem
