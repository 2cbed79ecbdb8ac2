#pragma once
// The exit statuses of the programs (`juggler` and its subcommands, and
// `juggler-emulator`): the one place they are defined (README "Exit status").

namespace juggler::common {

/// `juggler` (a run) and its subcommands (campaign, tune, replay).
enum ExitStatus : int {
  kExitOk = 0,  ///< the run juggled to its end (a tool: it did what it was asked)
  kExitDropped =
      1,  ///< a verdict was reported: dropped, carried, stalled, no ball, home not reached
  /// a fault stopped the arm, the run mode was refused before any motion (juggle in T1/T2, a home
  /// start too far), or the program failed (a tool: its error)
  kExitFault = 2,
  kExitUsage = 64,         ///< a usage or config error (BSD sysexits EX_USAGE)
  kExitExecFailed = 127,   ///< a child process could not be started (the shell's convention)
  kExitInterrupted = 130,  ///< ended early by SIGINT / SIGTERM (128 + SIGINT)
};

/// `juggler-emulator`.
enum EmulatorExit : int {
  kEmuOk = 0,          ///< ran to its end (duration or SIGINT/SIGTERM), no safety stop
  kEmuFailure = 2,     ///< a run-time failure (socket, DDS, plant)
  kEmuSafetyStop = 3,  ///< the "illegal axis delta" stop fired at least once
};

}  // namespace juggler::common
