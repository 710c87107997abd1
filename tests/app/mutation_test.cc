// The whole command under mutated input: the sample configs and a
// samples CSV with bytes flipped, lines deleted, duplicated or swapped,
// numbers replaced by NaN, infinities, huge and subnormal values, and the text
// truncated. `check` and `calibrate` on each must exit 0, 1 or 2 — never a
// signal, never a hang — and a result written as usable must be one.
//
// AUTOCAL_MUTATION_CASES sets the number of cases (default 40, the CI run),
// AUTOCAL_UNDER_TEST the binary;
// bench/mutate.sh runs thousands. Each case prints nothing unless it fails;
// a failure names the case's seed, and the mutated files are kept.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

#include "tests/common/cli.h"
#include "tests/common/text.h"

namespace {

using autocal::testing::Slurp;

namespace fs = std::filesystem;
using autocal::testing::Outcome;
using autocal::testing::RunAutocal;
const std::string kSource = AUTOCAL_SOURCE_DIR;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string Unlines(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

// One mutation of `text`, chosen and placed by `rng`.
std::string Mutate(const std::string& text, std::mt19937_64& rng) {
  auto pick = [&](size_t n) { return static_cast<size_t>(rng() % std::max<size_t>(n, 1)); };
  std::vector<std::string> lines = Lines(text);
  switch (rng() % 8) {
    case 0: {  // flip one to three bytes
      std::string s = text;
      for (int k = 0, n = 1 + static_cast<int>(rng() % 3); k < n && !s.empty(); ++k)
        s[pick(s.size())] ^= static_cast<char>(1 + rng() % 255);
      return s;
    }
    case 1:  // delete a line
      if (!lines.empty()) lines.erase(lines.begin() + pick(lines.size()));
      return Unlines(lines);
    case 2: {  // duplicate a line
      if (lines.empty()) return text;
      const size_t i = pick(lines.size());
      lines.insert(lines.begin() + i, lines[i]);
      return Unlines(lines);
    }
    case 3:  // swap two lines
      if (lines.size() > 1) std::swap(lines[pick(lines.size())], lines[pick(lines.size())]);
      return Unlines(lines);
    case 4:  // truncate
      return text.substr(0, pick(text.size()));
    default: {  // replace a number with an awkward value
      static const std::regex number(R"([-+]?[0-9]*\.?[0-9]+(e[-+]?[0-9]+)?)");
      static const char* awkward[] = {"nan", "inf", "-inf", "1e308", "-1e308", "0", "-0", "1e-320",
                                      "99999999999", "-1", "0.5", "1e9", ".nan", "2147483648"};
      std::vector<std::pair<size_t, size_t>> spans;
      for (auto it = std::sregex_iterator(text.begin(), text.end(), number); it != std::sregex_iterator(); ++it)
        spans.emplace_back(it->position(), it->length());
      if (spans.empty()) return text;
      const auto [at, len] = spans[pick(spans.size())];
      return text.substr(0, at) + awkward[pick(std::size(awkward))] + text.substr(at + len);
    }
  }
}

struct Source {
  std::string name, config, csv;  // csv: "" when the config simulates
};

// The binary under test: AUTOCAL_UNDER_TEST (bench/mutate.sh runs a copy, so a
// rebuild meanwhile does not change it), else the one built with the tests.
std::string Binary() {
  const char* env = std::getenv("AUTOCAL_UNDER_TEST");
  return env ? env : AUTOCAL_BINARY;
}

int Cases() {
  const char* env = std::getenv("AUTOCAL_MUTATION_CASES");
  return env ? std::max(1, std::atoi(env)) : 40;
}

TEST(Mutation, EveryMutatedInputEndsWithAnExitStatusNotASignal) {
  const fs::path dir = fs::temp_directory_path() / ("autocal_mutation_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // A samples-based config: the paper's rig with its simulated samples.
  ASSERT_EQ(RunAutocal("simulate '" + kSource + "/samples/paper_planar.yaml' --samples-only --out '" +
                       (dir / "paper.csv").string() + "'")
                .exit_code,
            0);
  std::string from_csv = Slurp(kSource + "/samples/paper_planar.yaml");
  from_csv = from_csv.substr(0, from_csv.find("data:")) + "data:\n  samples: s.csv\n";
  const std::vector<Source> sources = {
      {"paper_planar", Slurp(kSource + "/samples/paper_planar.yaml"), ""},
      {"stereo_arm6", Slurp(kSource + "/samples/stereo_arm6.yaml"), ""},
      {"paper_csv", from_csv, Slurp(dir / "paper.csv")},
  };
  const int cases = Cases();
  std::mt19937_64 rng(20261215);
  int exits[3] = {0, 0, 0};
  for (int c = 0; c < cases; ++c) {
    const Source& src = sources[c % sources.size()];
    const std::uint64_t seed = rng();
    std::mt19937_64 case_rng(seed);
    const fs::path work = dir / ("case_" + std::to_string(c));
    fs::create_directories(work);
    std::string config = src.config, csv = src.csv;
    // Mutate the config, the CSV or both, once or a few times.
    const int what = csv.empty() ? 0 : static_cast<int>(case_rng() % 3);
    for (int k = 0, n = 1 + static_cast<int>(case_rng() % 3); k < n; ++k) {
      if (what != 1) config = Mutate(config, case_rng);
      if (what != 0) csv = Mutate(csv, case_rng);
    }
    std::ofstream(work / "c.yaml", std::ios::binary) << config;
    if (!src.csv.empty()) std::ofstream(work / "s.csv", std::ios::binary) << csv;
    const std::string where = "case " + std::to_string(c) + " (" + src.name + ", seed " + std::to_string(seed) +
                              ", files in " + work.string() + ")";
    bool ok = true;
    for (const std::string cmd : {"check", "calibrate"}) {
      const std::string args = "timeout 120 '" + Binary() + "' " + cmd + " '" +
                               (work / "c.yaml").string() + "'" +
                               (cmd == "calibrate" ? " --out '" + (work / "r.yaml").string() + "'" : "");
      // Under timeout(1): 124 is a hang, 128 + n the signal n.
      const Outcome o = autocal::testing::RunCommand(args);
      EXPECT_TRUE(o.exit_code >= 0 && o.exit_code <= 2)
          << where << ": `autocal " << cmd << "` ended with " << o.exit_code
          << (o.exit_code == 124 ? " (timed out)" : o.exit_code < 0 ? " (a signal)" : "") << "\n" << o.output;
      ok = ok && o.exit_code >= 0 && o.exit_code <= 2;
      if (o.exit_code >= 0 && o.exit_code <= 2) ++exits[o.exit_code];
      if (cmd != "calibrate") continue;
      const bool written = fs::exists(work / "r.yaml");
      const std::string result = written ? Slurp(work / "r.yaml") : "";
      if (o.exit_code == 0) {
        // A usable result is one: every free parameter has a finite std.
        EXPECT_NE(result.find("usable: true"), std::string::npos) << where << "\n" << o.output;
        EXPECT_EQ(std::regex_search(result, std::regex(R"(std: ~, free: true)")), false) << where << "\n" << result;
      } else if (written) {
        EXPECT_NE(result.find("usable: false"), std::string::npos) << where << "\n" << o.output;
      }
      if (o.exit_code == 2) {
        EXPECT_FALSE(written) << where << ": bad input, yet a result was written\n" << o.output;
        EXPECT_NE(o.output.find("autocal: "), std::string::npos) << where << ": no sentence\n" << o.output;
      }
    }
    if (ok && !HasFailure()) fs::remove_all(work);
  }
  std::printf("%d cases: exit 0 %d times, 1 %d times, 2 %d times\n", cases, exits[0], exits[1], exits[2]);
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
