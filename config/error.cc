#include "config/error.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace autocal::config {

std::string InputError::Format() const {
  std::ostringstream out;
  out << file;
  if (line > 0) {
    out << ":" << line;
    if (column > 0) out << ":" << column;
  }
  out << ": " << message;
  return out.str();
}

int EditDistance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string Join(const std::vector<std::string>& words, const std::string& separator) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : separator) + w;
  return s;
}

std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  int best_d = 1 << 30;
  for (const std::string& c : candidates) {
    const int d = EditDistance(word, c);
    if (d < best_d) best_d = d, best = c;
  }
  const int limit = std::max(2, static_cast<int>(word.size()) / 3);
  if (best.empty()) return "";
  if (best_d > limit) {
    // A truncated name (arm.0.theta for arm.0.theta_off) is still worth a hint.
    for (const std::string& c : candidates)
      if (word.size() >= 3 && c.compare(0, word.size(), word) == 0) return " (did you mean '" + c + "'?)";
    return "";
  }
  return " (did you mean '" + best + "'?)";
}

bool WriteFileAtomically(const std::string& path, const std::string& contents, std::string* error) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  // The folder an output goes into is made, as --out DIR is.
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!folder.empty() && !std::filesystem::is_directory(folder, ec)) {
    std::filesystem::create_directories(folder, ec);
    if (ec) {
      if (error) *error = path + ": cannot create its folder " + folder.string() + " (" + ec.message() + ")";
      return false;
    }
  }
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      if (error) *error = path + ": cannot write the file (" + std::strerror(errno) + ")";
      return false;
    }
    out << contents;
    out.flush();
    if (!out) {
      if (error) *error = "cannot write " + tmp + ": " + std::strerror(errno);
      std::remove(tmp.c_str());
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (error) *error = "cannot rename " + tmp + " to " + path + ": " + std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace autocal::config
