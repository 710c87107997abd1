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

// `args` is appended to the binary's quoted path, as a shell would read it.
inline Outcome RunAutocal(const std::string& args) {
  const std::string cmd = "'" + std::string(AUTOCAL_BINARY) + "' " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace autocal::testing
