#include "progress.h"

#include <cmath>
#include <cstdio>
#include <unistd.h>

namespace geri::cli {

std::string formatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  char buffer[32];
  if (seconds < 60) {
    std::snprintf(buffer, sizeof buffer, "%.1fs", seconds);
  } else {
    const long s = std::lround(seconds);
    if (s < 3600) std::snprintf(buffer, sizeof buffer, "%ld:%02ld", s / 60, s % 60);
    else std::snprintf(buffer, sizeof buffer, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  }
  return buffer;
}

double etaSeconds(double elapsed, double fraction) {
  if (fraction >= 1.0) return 0.0;
  // The first tiles finish at the rate of start-up and cache warming, not of the render: an
  // extrapolation from them is off by orders of magnitude (a 2 s render opened with "ETA 24:14").
  if (elapsed < 2.0 || fraction < 0.05) return NAN;
  return elapsed * (1.0 - fraction) / fraction;
}

ProgressReporter::ProgressReporter(std::string label, Style style)
    : label_(std::move(label)), style_(style), start_(std::chrono::steady_clock::now()), lastPrint_(start_) {}

ProgressReporter::Style ProgressReporter::styleFor(bool quiet) {
  if (quiet) return Style::Quiet;
  return ::isatty(STDERR_FILENO) ? Style::Bar : Style::Lines;
}

void ProgressReporter::update(size_t done, size_t total) {
  if (style_ == Style::Quiet || total == 0) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double fraction = double(done) / double(total);
  const double eta = etaSeconds(elapsed, fraction);
  const int percent = int(fraction * 100.0);
  if (style_ == Style::Bar) {
    // Redraw at most ten times a second, and always at the end.
    if (done != total && now - lastPrint_ < std::chrono::milliseconds(100)) return;
    lastPrint_ = now;
    constexpr int kWidth = 30;
    const int filled = int(fraction * kWidth);
    std::string bar(size_t(filled), '#');
    bar.resize(kWidth, '-');
    std::fprintf(stderr, "\r%s [%s] %3d%%  %s elapsed, ETA %s  ", label_.c_str(), bar.c_str(), percent,
                 formatDuration(elapsed).c_str(), formatDuration(eta).c_str());
    std::fflush(stderr);
    barShown_ = true;
  } else {
    // A line per 10%, and not more often than once a second except for the last.
    const int decile = percent / 10;
    if (decile == lastPercentLine_) return;
    if (done != total && now - lastPrint_ < std::chrono::seconds(1) && lastPercentLine_ >= 0) return;
    lastPercentLine_ = decile;
    lastPrint_ = now;
    std::fprintf(stderr, "%s: %d%% (%s elapsed, ETA %s)\n", label_.c_str(), percent, formatDuration(elapsed).c_str(),
                 formatDuration(eta).c_str());
  }
}

void ProgressReporter::finish() {
  if (barShown_) std::fprintf(stderr, "\n");
  barShown_ = false;
}

}  // namespace geri::cli
