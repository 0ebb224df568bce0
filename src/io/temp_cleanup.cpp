#include "temp_cleanup.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <mutex>

namespace cloudcurves::io_detail {

namespace {

constexpr int kSlots = 64;
constexpr std::size_t kMaxPath = 4096;

// A slot is claimed (free -> writing), filled, then published (ready); the handler only reads
// ready slots, and uses nothing but unlink/rmdir on them (async-signal-safe).
enum State : int { free_slot = 0, writing = 1, ready = 2 };
struct Slot {
  std::atomic<int> state{free_slot};
  bool folder = false;
  char path[kMaxPath] = {};
};
Slot slots[kSlots];

const int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

void remove_guarded(int signal) {
  for (int pass = 0; pass < 2; ++pass)  // files first, so that the folders holding them are empty
    for (Slot& s : slots) {
      if (s.state.load(std::memory_order_acquire) != ready || s.folder != (pass == 1)) continue;
      if (s.folder) rmdir(s.path);
      else unlink(s.path);
    }
  // The default action now: the process ends as the signal says (exit status 128 + signal).
  struct sigaction action {};
  action.sa_handler = SIG_DFL;
  sigemptyset(&action.sa_mask);
  sigaction(signal, &action, nullptr);
  raise(signal);
}

void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int signal : kSignals) {
      struct sigaction current {};
      if (sigaction(signal, nullptr, &current) != 0 || current.sa_handler != SIG_DFL ||
          (current.sa_flags & SA_SIGINFO))
        continue;
      struct sigaction action {};
      action.sa_handler = remove_guarded;
      sigemptyset(&action.sa_mask);
      for (int other : kSignals) sigaddset(&action.sa_mask, other);  // one cleanup at a time
      sigaction(signal, &action, nullptr);
    }
  });
}

}  // namespace

TempPathGuard::TempPathGuard(const std::string& path, Kind kind) {
  std::error_code ec;
  const std::string absolute = std::filesystem::absolute(path, ec).string();
  if (ec || absolute.size() >= kMaxPath) return;
  install_handlers();
  for (int i = 0; i < kSlots; ++i) {
    int expected = free_slot;
    if (!slots[i].state.compare_exchange_strong(expected, writing, std::memory_order_acquire)) continue;
    slots[i].folder = kind == Kind::folder;
    std::memcpy(slots[i].path, absolute.c_str(), absolute.size() + 1);
    slots[i].state.store(ready, std::memory_order_release);
    slot_ = i;
    return;
  }
}

TempPathGuard& TempPathGuard::operator=(TempPathGuard&& other) noexcept {
  if (this != &other) {
    release();
    slot_ = other.slot_;
    other.slot_ = -1;
  }
  return *this;
}

void TempPathGuard::release() {
  if (slot_ < 0) return;
  slots[slot_].state.store(free_slot, std::memory_order_release);
  slot_ = -1;
}

}  // namespace cloudcurves::io_detail
