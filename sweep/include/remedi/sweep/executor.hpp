// Running a sweep's runs: each run is one `remedi run` child process (fork/exec of the
// remedi binary) writing DIR/runs/<id>/, and its outcome is recorded in
// DIR/runs/<id>/status.json when it ends. The local executor keeps N of them running; a
// Slurm array task runs the one of its index (runTask). docs/sweeps.md.
#pragma once

#include <atomic>
#include <string>

#include "remedi/sweep/sweep.hpp"

namespace remedi::sweep {

struct ExecOptions {
  /// The remedi binary: "/proc/self/exe" (what cmd_sweep passes) names, in the forked
  /// child, the very binary that runs the sweep, even if its file was rebuilt since.
  std::string binary;
  std::string root;                   ///< passed to the child as --root
  int jobs = 1;                       ///< runs at a time
  bool progress = true;               ///< the progress line on stderr
  std::atomic<bool>* stop = nullptr;  ///< set by SIGINT/SIGTERM: stop launching, wait
};

/// The folder of a run: DIR/runs/<id>.
std::string runDir(const std::string& dir, const Run& run);
/// True when DIR/runs/<id>/status.json records an ended run (passed, failed, invalid,
/// io_error or crashed): a resumed sweep skips it. An interrupted run has none.
bool runFinished(const std::string& dir, const Run& run);

struct LocalResult {
  std::size_t ran = 0, skipped = 0, passed = 0, failed = 0;  ///< failed: any outcome but passed
  bool interrupted = false;
};

/// Runs every unfinished run of the plan, `jobs` at a time. A run that fails, is invalid or
/// crashes is recorded and the others go on. On *stop, no new run starts, SIGINT goes to the
/// running children (they end at their next tick and write `"interrupted": true`), and their
/// runs stay unfinished (a second call runs them again).
LocalResult runLocal(const std::string& dir, const Plan& plan, const ExecOptions& options);

/// One run (a Slurm array task): runs it and records it; returns the child's exit status
/// (0 passed, 1 failed, 2 invalid, 3 output lost; 4 a crash).
int runTask(const std::string& dir, const Plan& plan, std::size_t index,
            const ExecOptions& options);

}  // namespace remedi::sweep
