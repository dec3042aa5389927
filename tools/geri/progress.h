// Progress reporting for long commands: a bar with elapsed time and ETA on a terminal,
// plain periodic lines otherwise, nothing when quiet.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace geri::cli {

class ProgressReporter {
 public:
  enum class Style { Bar, Lines, Quiet };
  ProgressReporter(std::string label, Style style);
  static Style styleFor(bool quiet);  // Bar when stderr is a terminal

  void update(size_t done, size_t total);  // not thread-safe: callers serialise
  void setLabel(std::string label) { label_ = std::move(label); }
  void finish();

 private:
  std::string label_;
  Style style_;
  std::chrono::steady_clock::time_point start_, lastPrint_;
  int lastPercentLine_ = -1;
  bool barShown_ = false;
};

// The estimated time left after `elapsed` seconds for `fraction` done, or NaN (shown "--:--")
// while there is no basis for one: under 2 s or under 5 % done.
double etaSeconds(double elapsed, double fraction);

std::string formatDuration(double seconds);

}  // namespace geri::cli
