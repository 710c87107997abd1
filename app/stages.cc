#include "app/stages.h"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/error.h"

namespace autocal::app {

namespace fs = std::filesystem;

namespace {

// FNV-1a, 64 bits: stable across runs and builds.
void Mix(const std::string& s, std::uint64_t* h) {
  for (unsigned char c : s) *h = (*h ^ c) * 1099511628211ull;
  *h = (*h ^ 0xff) * 1099511628211ull;  // separator
}

}  // namespace

std::string StageKey(const std::vector<std::string>& texts, const std::vector<std::string>& files) {
  std::uint64_t h = 14695981039346656037ull;
  Mix(AUTOCAL_VERSION, &h);
  for (const std::string& t : texts) Mix(t, &h);
  // The running binary too: a rebuilt autocal redoes its stages.
  std::vector<std::string> all = files;
  all.push_back("/proc/self/exe");
  for (const std::string& f : all) {
    std::error_code ec;
    std::ostringstream stat;
    stat << f << ":";
    const fs::path real = fs::canonical(f, ec);
    const auto size = ec ? 0 : fs::file_size(real, ec);
    if (ec) {
      stat << "missing";
    } else {
      stat << size << ":" << fs::last_write_time(real, ec).time_since_epoch().count();
    }
    Mix(stat.str(), &h);
  }
  std::ostringstream out;
  out << std::hex << h;
  return out.str();
}

bool StageCache::Done(const std::string& stage, const std::string& key) const {
  if (fresh_) return false;
  std::ifstream in(fs::path(dir_) / stage);
  std::string stored;
  return in && std::getline(in, stored) && stored == key;
}

bool StageCache::Finish(const std::string& stage, const std::string& key, std::string* error) const {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  return config::WriteFileAtomically((fs::path(dir_) / stage).string(), key + "\n", error);
}

void StageCache::Forget(const std::string& stage) const {
  std::error_code ec;
  fs::remove(fs::path(dir_) / stage, ec);
}

}  // namespace autocal::app
