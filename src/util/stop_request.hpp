// A clean stop on request: SIGINT, SIGTERM or SIGUSR1 ends the run after the step in progress,
// with a restart file and a summary, as time.wall_limit does. A second signal of the same kind
// acts as it would without the handler (the first one restores the default), so a run that is
// stuck in a step can still be killed.
#pragma once

namespace isph {

/// Installs the handlers (once per process, before the run starts).
void install_stop_handlers();

/// The signal that asked for a stop, 0 if none has.
int stop_signal();

/// "SIGINT", "SIGTERM", "SIGUSR1", or "a signal" for any other number.
const char* signal_name(int signal_number);

}  // namespace isph
