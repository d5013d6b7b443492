// src/harness/stop_signal.hpp
#include "harness/stop_signal.hpp"

#include <csignal>
#include <utility>

namespace daectl::harness {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void record_stop_signal(int signal) { g_stop_signal = signal; }

}  // namespace

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = record_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  // Past a file-size limit (ulimit -f) the kernel sends SIGXFSZ, whose default kills the program
  // mid-row with no message; ignored, the write fails with EFBIG instead and the CSV writer names
  // the file and the reason (the run ends with exit 1, its CSV left .partial).
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGXFSZ, &ignore, nullptr);
}

int stop_signal() noexcept { return g_stop_signal; }

const char* stop_signal_name() noexcept { return g_stop_signal == SIGTERM ? "SIGTERM" : "SIGINT"; }

RunMonitor stop_on_signal(RunMonitor inner) {
  return [inner = std::move(inner)](double t) {
    if (g_stop_signal != 0) return sim::LoopDecision::kStop;
    return inner ? inner(t) : sim::LoopDecision::kContinue;
  };
}

}  // namespace daectl::harness
