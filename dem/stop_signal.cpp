#include "dem/stop_signal.h"

#include <csignal>

namespace gouge::dem {

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
int g_depth = 0;
struct sigaction g_old_int {}, g_old_term {};

extern "C" void OnStopSignal(int sig) { g_stop_signal = sig; }

}  // namespace

StopSignalScope::StopSignalScope(bool on) : on_(on) {
  if (!on_ || g_depth++ > 0) return;
  g_stop_signal = 0;
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &g_old_int);
  sigaction(SIGTERM, &action, &g_old_term);
}

StopSignalScope::~StopSignalScope() {
  if (!on_ || --g_depth > 0) return;
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

int StopSignal() { return g_stop_signal; }

}  // namespace gouge::dem
