// What a command, or one stage of it, came to, and how a stage reports while
// it works. Stages never print: they return a value with an Outcome and speak
// through Hooks, which the console (app/console.h) binds to the terminal. The
// process exit status (docs/ARCHITECTURE.md) comes from an Outcome in one
// place, ExitStatus.
#pragma once

#include <functional>
#include <string>
#include <utility>

namespace autocal {

enum class Exit {
  kOk = 0,        // success
  kFailed = 1,    // the job ran but failed its own quality test
  kBadInput = 2,  // bad usage or bad input
};

struct Outcome {
  Exit exit = Exit::kOk;
  std::string message;  // one sentence naming the file, the place and the fix; empty on success

  bool ok() const { return exit == Exit::kOk; }
  static Outcome Ok() { return {}; }
  static Outcome Failed(std::string message) { return {Exit::kFailed, std::move(message)}; }
  static Outcome BadInput(std::string message) { return {Exit::kBadInput, std::move(message)}; }
};

// The one mapping from outcomes to exit codes.
inline int ExitStatus(const Outcome& outcome) { return static_cast<int>(outcome.exit); }

// A stage's value and how it went. The value is complete when the outcome is
// ok; on failure it holds what was done (a fit that did not converge is still
// reported, tracked samples are still written).
template <class T>
struct Staged {
  T value{};
  Outcome outcome;
};

// Reports a long step: done of total (total −1 when unknown); returns false
// when the user asked to stop (Ctrl-C).
using Progress = std::function<bool(long done, long total)>;

struct Hooks {
  std::function<void(const std::string& line)> note;          // a line for the user
  std::function<Progress(const std::string& what)> progress;  // a reporter for one long step
  std::function<bool()> stop_requested;                       // Ctrl-C, while a StopScope listens

  void Note(const std::string& line) const {
    if (note) note(line);
  }
  Progress ProgressOf(const std::string& what) const {
    return progress ? progress(what) : Progress([](long, long) { return true; });
  }
  bool StopRequested() const { return stop_requested && stop_requested(); }
};

}  // namespace autocal
