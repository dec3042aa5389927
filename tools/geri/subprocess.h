// Running another program (sbatch) and collecting what it prints.
#pragma once

#include <string>
#include <vector>

namespace geri::cli {

struct ProcessResult {
  bool started = false;  // false: the program was not found or could not be run (see `error`)
  int exitStatus = -1;   // its exit status, or 128 + the signal that ended it
  std::string out, err;  // what it wrote to stdout and stderr
  std::string error;     // why it could not be started
};

// Runs argv[0] (searched on PATH) with `argv`, standard input closed, and waits for it.
ProcessResult runProcess(const std::vector<std::string>& argv);

}  // namespace geri::cli
