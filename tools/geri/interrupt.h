// SIGINT and SIGTERM during a render: the first one asks the render to stop at the next tile
// boundary (a file being written is finished and renamed first, so nothing is left half-way);
// a second one ends the process at once.
#pragma once

#include <atomic>

namespace geri::cli {

class InterruptGuard {
 public:
  InterruptGuard();   // installs the handlers
  ~InterruptGuard();  // restores the previous ones
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  const std::atomic<bool>& requested() const;
  int signal() const;  // the signal received, 0 if none
};

}  // namespace geri::cli
