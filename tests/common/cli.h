// Running the built autocal binary from a test: exit code and output.
#pragma once

#include <array>
#include <cstdio>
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

// `args` is appended to the binary's quoted path, as a shell would read it. A
// signal that ends autocal shows as the shell's 128 + n.
inline Outcome RunAutocal(const std::string& args) {
  return RunCommand("'" + std::string(AUTOCAL_BINARY) + "' " + args);
}

}  // namespace autocal::testing
