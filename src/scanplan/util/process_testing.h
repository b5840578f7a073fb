// For tests of what happens to child processes: whether one has ended.
// Header-only and used by tests alone (util's and recon's), so no library
// carries it.
#pragma once

#include <signal.h>
#include <sys/types.h>

#include <fstream>
#include <string>

namespace scanplan {

// True when `pid` no longer exists or is a zombie (dead, not yet reaped by
// its parent, which for an orphan is init and may be slow). A pid reused by
// a new process would read as alive; tests look within seconds.
inline bool ProcessEnded(pid_t pid) {
  if (::kill(pid, 0) != 0) return true;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string pid_field, name, state;
  stat >> pid_field >> name >> state;
  return state == "Z" || state == "X";
}

}  // namespace scanplan
