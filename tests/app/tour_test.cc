// The README's tour, run as written: every ```sh block of README.md, in
// order, in a scratch folder laid out like a checkout (samples/ and
// build/app/autocal). So the tour's commands cannot drift from the README.
//
// What the test changes, and why:
//   - `./dev.sh run` is `build/app/autocal run` (dev.sh installs and builds
//     first; the build is this one) and `./dev.sh test` is left out;
//   - `sim-robot` runs in the background for the rest of the tour, as in
//     its own terminal, on a port the test picks instead of 7000, and the
//     `live` commands are pointed at it.
// A command's expected exit status is 0, or the one its comment names
// ("exit 1"). At the end nothing may lie outside autocal-out/.
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "tests/common/cli.h"

namespace {

namespace fs = std::filesystem;
using autocal::testing::Outcome;
using autocal::testing::RunCommand;

struct TourCommand {
  std::string line;   // as the README writes it, continuations joined
  int exit_code = 0;  // what its comment says it exits with
};

// The shell lines of every ```sh block, comments cut, `\` continuations joined.
std::vector<TourCommand> TourCommands(const std::string& readme) {
  std::vector<TourCommand> out;
  std::istringstream in(readme);
  bool inside = false;
  std::string pending;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("```", 0) == 0) {
      inside = !inside && line == "```sh";
      continue;
    }
    if (!inside) continue;
    std::string comment;
    if (const size_t hash = line.find(" #"); hash != std::string::npos) {
      comment = line.substr(hash);
      line = line.substr(0, hash);
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    const bool continued = !line.empty() && line.back() == '\\';
    if (continued) line.pop_back();
    pending += line;
    if (continued) continue;
    if (!pending.empty()) {
      TourCommand c;
      c.line = std::regex_replace(pending, std::regex(" +"), " ");
      std::smatch m;
      if (std::regex_search(comment, m, std::regex("exit ([0-9])"))) c.exit_code = std::stoi(m[1].str());
      out.push_back(c);
    }
    pending.clear();
  }
  return out;
}

// Two free loopback ports in a row (the robot's and its cameras'), as the OS
// hands them out.
int FreePortPair() {
  for (int attempt = 0; attempt < 50; ++attempt) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    const int port = ntohs(a.sin_port);
    const int next = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in b = a;
    b.sin_port = htons(port + 1);
    const bool free = port < 65535 && ::bind(next, reinterpret_cast<sockaddr*>(&b), sizeof b) == 0;
    ::close(next);
    ::close(fd);
    if (free) return port;
  }
  return 0;
}

TEST(Tour, TheReadmesCommandsRunInOrderAndWriteOnlyUnderAutocalOut) {
  const fs::path dir = fs::temp_directory_path() / ("autocal_tour_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "build/app");
  fs::create_directory_symlink(fs::path(AUTOCAL_SOURCE_DIR) / "samples", dir / "samples");
  fs::create_symlink(autocal::testing::Binary(), dir / "build/app/autocal");
  std::ifstream readme(fs::path(AUTOCAL_SOURCE_DIR) / "README.md");
  std::stringstream text;
  text << readme.rdbuf();
  const std::vector<TourCommand> commands = TourCommands(text.str());
  ASSERT_GT(commands.size(), 20u) << "the README's tour has fewer commands than it did";

  const int port = FreePortPair();
  ASSERT_GT(port, 0);
  const std::string robot = " --robot tcp://127.0.0.1:" + std::to_string(port) + " --left http://127.0.0.1:" +
                            std::to_string(port + 1) + "/left.mjpg --right http://127.0.0.1:" +
                            std::to_string(port + 1) + "/right.mjpg";
  pid_t sim_robot = -1;
  int ran = 0;
  for (const TourCommand& c : commands) {
    std::string line = c.line;
    if (line == "./dev.sh test") continue;
    if (line == "./dev.sh run") line = "build/app/autocal run";
    if (line.find(" sim-robot ") != std::string::npos) {
      line = std::regex_replace(line, std::regex("--port [0-9]+"), "--port " + std::to_string(port));
      // Its own terminal: in the background, bounded, until the tour ends.
      const std::string log = (dir / "sim-robot.log").string();
      const Outcome started = RunCommand("cd '" + dir.string() + "' && (timeout 1200 " + line + " > '" + log +
                                         "' 2>&1 & echo $!)");
      sim_robot = std::atoi(started.output.c_str());
      ASSERT_GT(sim_robot, 0) << started.output;
      continue;
    }
    if (line.find(" live ") != std::string::npos) line += robot;
    const Outcome o = RunCommand("cd '" + dir.string() + "' && timeout 900 " + line);
    ++ran;
    EXPECT_EQ(o.exit_code, c.exit_code) << "README: " << c.line << "\n" << o.output;
    if (o.exit_code != c.exit_code) break;  // the rest of the tour depends on it
  }
  if (sim_robot > 0) ::kill(sim_robot, SIGINT);
  EXPECT_GT(ran, 20);
  // The tour writes only under autocal-out/.
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == "autocal-out" || name == "samples" || name == "build" || name == "sim-robot.log")
        << "the tour wrote " << entry.path();
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

}  // namespace
