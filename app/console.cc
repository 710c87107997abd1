#include "app/console.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>

#include <unistd.h>

namespace autocal::app {

namespace {

volatile std::sig_atomic_t interrupted = 0;
extern "C" void OnInterrupt(int) { interrupted = 1; }

// While a long step runs, Ctrl-C asks it to stop instead of killing the
// process; outside one it does what it always does.
int listening = 0;
void (*previous)(int) = SIG_DFL;

void Listen() {
  if (listening++ == 0) {
    interrupted = 0;
    previous = std::signal(SIGINT, OnInterrupt);
    if (previous == SIG_ERR) previous = SIG_DFL;
  }
}
void StopListening() {
  if (--listening == 0) std::signal(SIGINT, previous);
}

// Count, rate and time left on one line, at most five times a second.
class ProgressLine {
 public:
  explicit ProgressLine(std::string what) : what_(std::move(what)), start_(Clock::now()), tty_(isatty(2)) {
    Listen();
  }
  ~ProgressLine() {
    if (tty_ && shown_ != Clock::time_point() && !finished_) std::fprintf(stderr, "\n");
    StopListening();
  }
  void Show(long done, long total) {
    if (!tty_) return;
    const Clock::time_point now = Clock::now();
    const bool last = total >= 0 && done >= total;
    if (finished_ || (!last && now - shown_ < std::chrono::milliseconds(200))) return;
    shown_ = now;
    const double s = std::chrono::duration<double>(now - start_).count();
    const double rate = done / std::max(s, 1e-9);
    if (total >= 0)
      std::fprintf(stderr, "\r%s %ld/%ld (%.0f/s, %.0f s left)   ", what_.c_str(), done, total, rate,
                   (total - done) / std::max(rate, 1e-9));
    else
      std::fprintf(stderr, "\r%s %ld (%.0f/s)   ", what_.c_str(), done, rate);
    if (last) std::fprintf(stderr, "\n"), finished_ = true;
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string what_;
  Clock::time_point start_, shown_;
  bool tty_, finished_ = false;
};

}  // namespace

void Console::Print(const std::string& text) const {
  // Stages of the live loop speak from several threads: one line at a time.
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  std::cout << text;
  std::cout.flush();
}

void Console::Line(const std::string& line) const { Print(line + "\n"); }

void Console::Problem(const std::string& sentence) const { std::cerr << "autocal: " << sentence << "\n"; }

StopScope::StopScope() { Listen(); }
StopScope::~StopScope() { StopListening(); }

Hooks Console::StageHooks() const {
  Hooks hooks;
  hooks.note = [this](const std::string& line) { Line(line); };
  hooks.stop_requested = [] { return interrupted != 0; };
  hooks.progress = [](const std::string& what) {
    auto line = std::make_shared<ProgressLine>(what);
    return Progress([line](long done, long total) {
      line->Show(done, total);
      return !interrupted;
    });
  };
  return hooks;
}

int Console::Finish(const Outcome& outcome) const {
  if (!outcome.ok() && !outcome.message.empty()) Problem(outcome.message);
  return ExitStatus(outcome);
}

bool Console::Interrupted() { return interrupted != 0; }

}  // namespace autocal::app
