#include "util/stop_request.hpp"

#include <csignal>
#include <initializer_list>

namespace isph {

namespace {
// Written by the handler only: a lock-free atomic type is the one thing a handler may set.
volatile std::sig_atomic_t requested_signal = 0;

extern "C" void request_stop(int signal_number) { requested_signal = signal_number; }
}  // namespace

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  // SA_RESETHAND: the second signal takes the default action; SA_RESTART: system calls in
  // progress (file writes, MPI's sockets) carry on rather than failing with EINTR.
  action.sa_flags = SA_RESETHAND | SA_RESTART;
  for (int s : {SIGINT, SIGTERM, SIGUSR1}) sigaction(s, &action, nullptr);
}

int stop_signal() { return requested_signal; }

const char* signal_name(int signal_number) {
  switch (signal_number) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGUSR1: return "SIGUSR1";
    default: return "a signal";
  }
}

}  // namespace isph
