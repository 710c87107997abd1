// The terminal: the only place autocal's commands write to. Text goes to
// stdout, problems to stderr as "autocal: <sentence>", progress to a single
// line on stderr when it is a terminal (nothing otherwise). Ctrl-C during a
// long step is caught and turned into a stop request (Progress returns false),
// so the step ends cleanly and keeps what it finished.
#pragma once

#include <string>

#include "base/outcome.h"

namespace autocal::app {

class Console {
 public:
  Console() = default;
  Console(const Console&) = delete;
  Console& operator=(const Console&) = delete;

  void Print(const std::string& text) const;    // as it is (add the newline yourself)
  void Line(const std::string& line) const;     // one line
  void Problem(const std::string& sentence) const;  // "autocal: " + sentence on stderr

  // Hooks bound to this console, for stages.
  Hooks StageHooks() const;

  // Prints the outcome's sentence when it is not success and returns the exit
  // status (ExitStatus).
  int Finish(const Outcome& outcome) const;

  // True once Ctrl-C was pressed during a long step.
  static bool Interrupted();
};

// While one lives, Ctrl-C sets Console::Interrupted (and Hooks::stop_requested)
// instead of ending the process: for loops that stop themselves cleanly.
class StopScope {
 public:
  StopScope();
  ~StopScope();
  StopScope(const StopScope&) = delete;
  StopScope& operator=(const StopScope&) = delete;
};

}  // namespace autocal::app
