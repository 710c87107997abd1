// Helpers the tests share: a file's whole text, a config edited by replacing
// one fragment (a test whose fragment is gone fails loudly), a scratch
// folder per test and a file written in it.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

namespace autocal::testing {

inline std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// `text` with the first `from` replaced by `to`; throws when there is none.
inline std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("test bug: no '" + from + "'");
  return text.replace(at, from.size(), to);
}

}  // namespace autocal::testing

namespace autocal::testing {

// A fresh folder for the running test: <tmp>/<prefix>_<pid>_<test name>.
inline std::filesystem::path ScratchDir(const std::string& prefix) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      (prefix + "_" + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Writes `text` to dir/name (creating the folders it needs); its path.
inline std::string WriteIn(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  std::filesystem::create_directories((dir / name).parent_path());
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

}  // namespace autocal::testing
