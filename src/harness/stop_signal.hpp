#pragma once
// SIGINT and SIGTERM as a request to stop a run at the next control sample, shared by the
// `daectl` program and the example programs: the handler only records the signal; a RunMonitor
// built here sees it and ends the run (harness::RunInterrupted, the CSV left `.partial`). A
// second signal ends the program at once (the handler is installed with SA_RESETHAND).

#include "harness/run_settings.hpp"

namespace daectl::harness {

/// Installs the handlers for SIGINT and SIGTERM and ignores SIGXFSZ, so that a file-size limit
/// is a write error naming the file (EFBIG) rather than a kill (idempotent).
void install_stop_handlers();

/// The signal that asked to stop (SIGINT or SIGTERM), 0 when none did.
int stop_signal() noexcept;

/// "SIGINT" or "SIGTERM".
const char* stop_signal_name() noexcept;

/// A monitor that stops the run once a signal arrived and otherwise calls `inner` (if any).
RunMonitor stop_on_signal(RunMonitor inner = {});

}  // namespace daectl::harness
