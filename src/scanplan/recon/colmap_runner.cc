#include "scanplan/recon/colmap_runner.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <thread>

#include "scanplan/util/interrupt.h"
#include "scanplan/util/log.h"
#include "scanplan/util/timer.h"

extern char** environ;

namespace scanplan {
namespace {

namespace fs = std::filesystem;

// Looks `name` up like execvp does: a name with a '/' is a path, anything
// else is searched in PATH. Empty when not found or not executable.
fs::path FindExecutable(const std::string& name) {
  if (name.find('/') != std::string::npos) {
    return access(name.c_str(), X_OK) == 0 ? fs::path(name) : fs::path();
  }
  const char* path_env = std::getenv("PATH");
  const std::string path = path_env != nullptr ? path_env : "/usr/bin:/bin";
  size_t begin = 0;
  while (begin <= path.size()) {
    const size_t end = std::min(path.find(':', begin), path.size());
    const fs::path candidate = fs::path(path.substr(begin, end - begin)) / name;
    std::error_code error;
    if (end > begin && fs::is_regular_file(candidate, error) &&
        access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
    begin = end + 1;
  }
  return {};
}

// The environment of the child: ours plus QT_QPA_PLATFORM=offscreen (COLMAP
// links Qt, which otherwise looks for a display even in command-line mode).
std::vector<std::string> ChildEnvironment() {
  std::vector<std::string> env;
  for (char** entry = environ; *entry != nullptr; ++entry) {
    if (std::strncmp(*entry, "QT_QPA_PLATFORM=", 16) != 0) env.emplace_back(*entry);
  }
  env.emplace_back("QT_QPA_PLATFORM=offscreen");
  return env;
}

std::string FailureMessage(const std::string& command, const fs::path& log_path,
                           const std::string& what) {
  const std::string tail = TailOfFile(log_path);
  return fmt::format("colmap {} {}; its log is {}{}{}", command, what, log_path.string(),
                     tail.empty() ? "" : ", ending:\n", tail);
}

}  // namespace

Status ColmapRunnerOptions::Check() const {
  if (!(time_limit_s > 0.0)) {
    return InvalidArgumentError(
        fmt::format("ColmapRunnerOptions::time_limit_s = {} must be > 0", time_limit_s));
  }
  if (num_threads == 0 || num_threads < -1) {
    return InvalidArgumentError(fmt::format(
        "ColmapRunnerOptions::num_threads = {} must be -1 (all cores) or >= 1", num_threads));
  }
  if (log_dir.empty()) {
    return InvalidArgumentError(
        "ColmapRunnerOptions::log_dir is empty: name a folder for the logs");
  }
  return OkStatus();
}

StatusOr<ColmapRunner> ColmapRunner::Create(const ColmapRunnerOptions& options) {
  RETURN_IF_ERROR(options.Check());
  std::string name = options.executable;
  if (name.empty()) {
    const char* from_env = std::getenv("SCANPLAN_COLMAP");
    name = from_env != nullptr && *from_env != '\0' ? from_env : "colmap";
  }
  fs::path executable = FindExecutable(name);
  if (executable.empty()) {
    return UnavailableError(fmt::format(
        "COLMAP not found: '{}' is not an executable on PATH; install the Debian package "
        "colmap (scripts/install_deps.sh) or set SCANPLAN_COLMAP to its path",
        name));
  }
  std::error_code error;
  fs::create_directories(options.log_dir, error);
  if (error) {
    return FailedPreconditionError(fmt::format("cannot create the COLMAP log folder {}: {}",
                                               options.log_dir.string(), error.message()));
  }
  return ColmapRunner(options, std::move(executable));
}

namespace {

// A hand-written spawn rather than a library (Boost.Process 1.74 needs
// Boost.Filesystem and still cannot kill a process group). fork + exec
// rather than posix_spawn, which cannot ask for PR_SET_PDEATHSIG: the child
// gets its own process group, so a time limit, a cancel or Ctrl-C kills it
// and anything it started, and SIGKILL when scanplan dies, so a SIGKILLed
// scanplan leaves no COLMAP writing the database. Between fork and exec the
// child calls only async-signal-safe functions; an exec failure comes back
// through a close-on-exec pipe.
StatusOr<pid_t> SpawnInOwnGroup(char* const argv[], char* const envp[], const fs::path& log_path) {
  int report[2];
  if (pipe2(report, O_CLOEXEC) != 0) {
    return UnavailableError(fmt::format("cannot start colmap: pipe: {}", std::strerror(errno)));
  }
  const pid_t parent = getpid();
  const char* log = log_path.c_str();
  const pid_t pid = fork();
  if (pid < 0) {
    const int error = errno;
    close(report[0]);
    close(report[1]);
    return UnavailableError(fmt::format("cannot start colmap: fork: {}", std::strerror(error)));
  }
  if (pid == 0) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // scanplan died before the line above
    const int in = open("/dev/null", O_RDONLY);
    const int out = open(log, O_WRONLY | O_APPEND);
    if (in >= 0 && out >= 0 && dup2(in, STDIN_FILENO) >= 0 && dup2(out, STDOUT_FILENO) >= 0 &&
        dup2(out, STDERR_FILENO) >= 0) {
      if (in > STDERR_FILENO) close(in);
      if (out > STDERR_FILENO) close(out);
      execve(argv[0], argv, envp);
    }
    const int error = errno;
    (void)!write(report[1], &error, sizeof(error));
    _exit(127);
  }
  // Also here, so the group exists before anyone signals it, whichever of
  // the two runs first.
  setpgid(pid, pid);
  close(report[1]);
  int child_error = 0;
  ssize_t got = 0;
  while ((got = read(report[0], &child_error, sizeof(child_error))) < 0 && errno == EINTR) {
  }
  close(report[0]);
  if (got > 0) {  // exec did not happen: reap the child and say why
    while (waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
    }
    return UnavailableError(std::strerror(child_error));
  }
  return pid;
}

}  // namespace

StatusOr<ColmapRun> ColmapRunner::Run(const std::string& command, const ColmapArgs& args,
                                      const ProgressCallback& progress) {
  ColmapRun run{
      .command = command,
      .log_path = options_.log_dir / fmt::format("{:02d}_{}.log", runs_.size() + 1, command)};
  std::vector<std::string> argv_storage = {executable_.string(), command};
  for (const auto& [name, value] : args) {
    argv_storage.push_back(name);
    argv_storage.push_back(value);
  }
  {  // The log starts with the command line, so it can be re-run by hand.
    std::ofstream log(run.log_path, std::ios::trunc);
    if (!log) {
      return FailedPreconditionError(
          fmt::format("cannot write the COLMAP log {}", run.log_path.string()));
    }
    log << "$";
    for (const std::string& arg : argv_storage) log << ' ' << arg;
    log << "\n";
  }
  std::vector<char*> argv;
  for (std::string& arg : argv_storage) argv.push_back(arg.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_storage = ChildEnvironment();
  std::vector<char*> envp;
  for (std::string& entry : env_storage) envp.push_back(entry.data());
  envp.push_back(nullptr);

  LogInfo("colmap {} (log {})", command, run.log_path.string());
  Timer timer;
  const StatusOr<pid_t> spawned = SpawnInOwnGroup(argv.data(), envp.data(), run.log_path);
  if (!spawned.ok()) {
    return UnavailableError(FailureMessage(
        command, run.log_path, fmt::format("could not start: {}", spawned.status().message())));
  }
  const pid_t pid = *spawned;
  // Killed with scanplan on Ctrl-C or SIGTERM (util/interrupt.h).
  const ScopedChildGroup child_group(pid);

  // Poll: COLMAP runs for seconds to minutes, so 20 ms of latency is nothing
  // and keeps this free of signal handlers.
  int wait_status = 0;
  double last_progress_s = 0.0;
  std::string stopped_because;
  while (true) {
    const pid_t done = waitpid(pid, &wait_status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) {
      return InternalError(fmt::format("waitpid for colmap {}: {}", command, std::strerror(errno)));
    }
    const double elapsed_s = timer.ElapsedSeconds();
    bool stop = false;
    if (elapsed_s > options_.time_limit_s) {
      stopped_because = fmt::format("ran longer than its time limit of {:.0f} s and was killed",
                                    options_.time_limit_s);
      stop = true;
    } else if (progress && elapsed_s - last_progress_s >= 0.5) {
      last_progress_s = elapsed_s;
      if (!progress(Progress{.stage = command, .done = static_cast<size_t>(elapsed_s)})) {
        stopped_because = "was cancelled";
        stop = true;
      }
    }
    if (stop) {
      kill(-pid, SIGKILL);
      while (waitpid(pid, &wait_status, 0) < 0 && errno == EINTR) {
      }
      if (stopped_because == "was cancelled") {
        return CancelledError(
            fmt::format("colmap {} was cancelled; its log is {}", command, run.log_path.string()));
      }
      return UnavailableError(FailureMessage(command, run.log_path, stopped_because));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  run.seconds = timer.ElapsedSeconds();
  if (WIFSIGNALED(wait_status)) {
    return UnavailableError(
        FailureMessage(command, run.log_path,
                       fmt::format("was killed by signal {} ({})", WTERMSIG(wait_status),
                                   strsignal(WTERMSIG(wait_status)))));
  }
  if (WEXITSTATUS(wait_status) != 0) {
    return UnavailableError(FailureMessage(
        command, run.log_path, fmt::format("failed with exit code {}", WEXITSTATUS(wait_status))));
  }
  runs_.push_back(run);
  return run;
}

std::pair<std::string, std::string> ColmapCameraArgs(const Camera& camera) {
  std::string params;
  for (size_t i = 0; i < camera.params.size(); ++i) {
    params += fmt::format("{}{:.17g}", i == 0 ? "" : ",", camera.params[i]);
  }
  return {std::string(CameraModelName(camera.model)), params};
}

std::string TailOfFile(const fs::path& path, int max_lines) {
  std::ifstream in(path);
  if (!in) return "";
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    // COLMAP redraws progress with '\r': keep what was drawn last.
    const size_t cr = line.find_last_of('\r', line.size() >= 2 ? line.size() - 2 : 0);
    if (cr != std::string::npos && cr + 1 < line.size()) line = line.substr(cr + 1);
    lines.push_back(line);
    if (static_cast<int>(lines.size()) > max_lines) lines.pop_front();
  }
  std::string tail;
  for (const std::string& l : lines) tail += "  | " + l + "\n";
  if (!tail.empty()) tail.pop_back();
  return tail;
}

}  // namespace scanplan
