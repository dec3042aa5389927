#include "interrupt.h"

#include <csignal>

namespace geri::cli {

namespace {

std::atomic<bool> stopRequested{false};
volatile std::sig_atomic_t receivedSignal = 0;
struct sigaction previousInt, previousTerm;

void onSignal(int sig) {
  if (stopRequested.load()) {
    // The second signal: the default action, now.
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  receivedSignal = sig;
  stopRequested.store(true);
}

}  // namespace

InterruptGuard::InterruptGuard() {
  struct sigaction action = {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previousInt);
  sigaction(SIGTERM, &action, &previousTerm);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &previousInt, nullptr);
  sigaction(SIGTERM, &previousTerm, nullptr);
}

const std::atomic<bool>& InterruptGuard::requested() const { return stopRequested; }

int InterruptGuard::signal() const { return int(receivedSignal); }

}  // namespace geri::cli
