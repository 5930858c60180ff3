// The process's start: its standard descriptors, and the stop signals.
//
// fds 0-2 are made valid first (/dev/null on any closed one): otherwise the first device opened
// (the sim board's CAN socketpair) gets fd 1 and the answers of --stdio go into the CAN bus.
//
// SIGTERM, SIGINT and SIGHUP as a descriptor: blocked in every thread (set before any thread starts) and
// read from a signalfd that the command channels poll with their input, so a stop signal is seen
// between requests, never in the middle of one (a localization in flight is finished and answered).
#pragma once

namespace hybridloc::firmware {

// Opens /dev/null on each of fds 0, 1 and 2 that is closed; false when that fails.
bool standard_fds_open();

// Blocks SIGTERM, SIGINT and SIGHUP, ignores SIGPIPE and SIGXFSZ and opens the signalfd (non-blocking); -1 on
// failure. Call before the board starts threads: they inherit the mask.
int stop_signals_open();
// The stop signal received so far (SIGTERM, SIGINT or SIGHUP), or 0; reads the descriptor without waiting.
int stop_signal(int fd);
// "SIGTERM", "SIGINT", "SIGHUP" or "signal".
const char* stop_signal_name(int signo);

}  // namespace hybridloc::firmware
