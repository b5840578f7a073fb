#pragma once
// Runs the `colmap` command-line program (COLMAP 3.8, Debian's CPU build) as
// a child process: headless, with a time limit, progress and cancellation,
// and its output kept in a log file whose path every error names.
//
// Debian's build needs `--SiftExtraction.use_gpu 0` / `--SiftMatching.use_gpu
// 0` (the GPU path aborts without a display) and QT_QPA_PLATFORM=offscreen;
// the typed helpers below always pass them (shared/reference/colmap.md).
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "scanplan/geometry/camera.h"
#include "scanplan/util/progress.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct ColmapRunnerOptions {
  // The program: a name looked up on PATH, or a path. Empty = "colmap", or
  // the SCANPLAN_COLMAP environment variable when it is set.
  std::string executable;
  // Wall-clock limit of one COLMAP command, seconds, > 0. The child (and its
  // process group) is killed when it runs longer.
  double time_limit_s = 3600.0;
  // Threads COLMAP may use; -1 = all cores.
  int num_threads = -1;
  // Folder the logs go to (one file per command: NN_<command>.log); created
  // when missing. Required.
  std::filesystem::path log_dir;

  Status Check() const;
};

// One finished COLMAP command.
struct ColmapRun {
  std::string command;             // e.g. "feature_extractor"
  std::filesystem::path log_path;  // its stdout and stderr
  double seconds = 0.0;            // wall time
};

// A COLMAP argument: "--name" and its value ("--SiftExtraction.use_gpu", "0").
using ColmapArgs = std::vector<std::pair<std::string, std::string>>;

// Not thread-safe: one runner runs one command at a time.
class ColmapRunner {
 public:
  // Finds the executable (UNAVAILABLE "colmap not found ... install the
  // Debian package colmap (scripts/install_deps.sh)" when it is not on PATH
  // or not executable) and creates the log folder.
  static StatusOr<ColmapRunner> Create(const ColmapRunnerOptions& options);

  // Runs `colmap <command> <args...>`. `progress` is called about every
  // 0.5 s with stage = command, done = elapsed seconds, total = 0 (COLMAP
  // reports no fraction done); returning false kills the child and gives
  // CANCELLED. The child runs in its own process group (killed whole on a
  // time limit, a cancel, or Ctrl-C and SIGTERM through util/interrupt.h)
  // and gets SIGKILL when scanplan dies, so a killed run leaves no COLMAP
  // writing the database.
  // Errors: UNAVAILABLE when it cannot start, exits non-zero or is killed by
  // a signal or runs past the time limit ("ran longer than its time
  // limit"); every message names the command and the log file and quotes the
  // log's last lines.
  StatusOr<ColmapRun> Run(const std::string& command, const ColmapArgs& args,
                          const ProgressCallback& progress = nullptr);

  // The runs so far, in order.
  const std::vector<ColmapRun>& runs() const { return runs_; }
  const std::filesystem::path& executable() const { return executable_; }
  const ColmapRunnerOptions& options() const { return options_; }

 private:
  ColmapRunner(ColmapRunnerOptions options, std::filesystem::path executable)
      : options_(std::move(options)), executable_(std::move(executable)) {}

  ColmapRunnerOptions options_;
  std::filesystem::path executable_;
  std::vector<ColmapRun> runs_;
};

// COLMAP's `--ImageReader.camera_model` / `camera_params` for a camera:
// the model name ("PINHOLE") and its parameters as "p1,p2,..." in COLMAP's
// order, printed with 17 significant digits.
std::pair<std::string, std::string> ColmapCameraArgs(const Camera& camera);

// The last `max_lines` lines of a text file ("" when unreadable).
std::string TailOfFile(const std::filesystem::path& path, int max_lines = 12);

}  // namespace scanplan
