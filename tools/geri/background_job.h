// One job at a time on a thread of its own: a sequence's frames are written while the next one
// renders, so the writes (compression, the file system) cost the sequence little wall time.
#pragma once

#include <exception>
#include <functional>
#include <thread>
#include <utility>

namespace geri::cli {

class BackgroundJob {
 public:
  BackgroundJob() = default;
  BackgroundJob(const BackgroundJob&) = delete;
  BackgroundJob& operator=(const BackgroundJob&) = delete;
  // Waits for a running job (what it threw is dropped: the program is already leaving by an error).
  ~BackgroundJob();

  // Waits for the job before (rethrowing what it threw, and then `job` is not started), then
  // starts `job`.
  void start(std::function<void()> job);
  // Waits for the running job, if any, and rethrows what it threw.
  void wait();

 private:
  std::thread thread_;
  std::exception_ptr error_;
};

}  // namespace geri::cli
