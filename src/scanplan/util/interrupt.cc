#include "scanplan/util/interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstring>

#include "scanplan/util/log.h"

namespace scanplan {
namespace {

constexpr size_t kMaxPath = 4096;

// Slot states: 0 free, 1 being written, 2 ready (the handler reads only 2).
std::array<std::atomic<int>, kMaxRegistered> g_child_state{};
std::array<std::atomic<pid_t>, kMaxRegistered> g_child_group{};
std::array<std::atomic<int>, kMaxRegistered> g_temp_state{};
char g_temp_path[kMaxRegistered][kMaxPath];

int TakeSlot(std::array<std::atomic<int>, kMaxRegistered>& states) {
  for (int i = 0; i < kMaxRegistered; ++i) {
    int expected = 0;
    if (states[i].compare_exchange_strong(expected, 1)) return i;
  }
  return -1;
}

void OnInterrupt(int signal_number) {
  for (int i = 0; i < kMaxRegistered; ++i) {
    if (g_child_state[i].load() == 2) kill(-g_child_group[i].load(), SIGKILL);
  }
  for (int i = 0; i < kMaxRegistered; ++i) {
    if (g_temp_state[i].load() == 2) unlink(g_temp_path[i]);
  }
  signal(signal_number, SIG_DFL);
  raise(signal_number);
}

}  // namespace

void InstallInterruptHandlers() {
  static std::atomic<bool> installed{false};
  if (installed.exchange(true)) return;
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  sigaddset(&action.sa_mask, SIGINT);
  sigaddset(&action.sa_mask, SIGTERM);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

ScopedChildGroup::ScopedChildGroup(pid_t process_group) : slot_(TakeSlot(g_child_state)) {
  if (slot_ < 0) {
    LogWarning("more than {} child processes at once: process group {} is not ended on Ctrl-C",
               kMaxRegistered, process_group);
    return;
  }
  g_child_group[slot_].store(process_group);
  g_child_state[slot_].store(2);
}

ScopedChildGroup::~ScopedChildGroup() {
  if (slot_ >= 0) g_child_state[slot_].store(0);
}

ScopedTemporaryFile::ScopedTemporaryFile(const std::filesystem::path& path)
    : slot_(path.native().size() < kMaxPath ? TakeSlot(g_temp_state) : -1) {
  if (slot_ < 0) return;
  std::memcpy(g_temp_path[slot_], path.c_str(), path.native().size() + 1);
  g_temp_state[slot_].store(2);
}

ScopedTemporaryFile::~ScopedTemporaryFile() {
  if (slot_ >= 0) g_temp_state[slot_].store(0);
}

}  // namespace scanplan
