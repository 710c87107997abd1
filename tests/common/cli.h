// Running the built autocal binary from a test: exit code and output.
#pragma once

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/wait.h>

namespace autocal::testing {

struct Outcome {
  int exit_code;
  std::string output;  // stdout and stderr together
};

// A shell command line; the exit code is −1 when the shell itself was killed.
inline Outcome RunCommand(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// The autocal binary under test: the one built with the tests, or another
// build's named by AUTOCAL_TEST_BINARY (to show a test fails on older code).
inline std::string Binary() {
  const char* other = std::getenv("AUTOCAL_TEST_BINARY");
  return other && *other ? other : AUTOCAL_BINARY;
}

// `args` is appended to the binary's quoted path, as a shell would read it. A
// signal that ends autocal shows as the shell's 128 + n.
inline Outcome RunAutocal(const std::string& args) { return RunCommand("'" + Binary() + "' " + args); }

}  // namespace autocal::testing
