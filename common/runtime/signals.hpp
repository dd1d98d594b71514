#pragma once
/// The one SIGINT/SIGTERM handling of every teleop process (services and the launcher): the
/// signals set a process-wide stop flag that the loops poll; nothing else happens in the handler.
#include <atomic>

namespace teleop::runtime {

/// Installs SIGINT and SIGTERM handlers that set the stop flag, without SA_RESTART so a blocking
/// poll() or wait wakes at once, and ignores SIGPIPE (a closed log pipe must not kill a service or
/// the launcher; the write then fails with EPIPE instead).
void install_stop_signal_handlers();

/// The flag the handlers set. Loops poll it; a run's own stop conditions (RUN_STOP) may set it too.
std::atomic<bool>& stop_flag();

/// True once SIGINT/SIGTERM arrived or request_stop() was called.
inline bool stop_requested() { return stop_flag().load(); }
/// Sets the stop flag as a signal would (tests, RUN_STOP).
inline void request_stop() { stop_flag().store(true); }
/// Clears the stop flag (tests that run several sessions in one process).
inline void clear_stop() { stop_flag().store(false); }

}  // namespace teleop::runtime
