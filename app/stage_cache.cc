#include "app/stage_cache.h"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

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

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string SectionsText(const std::string& path, const std::vector<std::string>& sections) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    YAML::Emitter out;
    out << YAML::BeginMap;
    for (const std::string& s : sections)
      if (root[s]) out << YAML::Key << s << YAML::Value << root[s];
    out << YAML::EndMap;
    return out.c_str();
  } catch (const YAML::Exception&) {
    return ReadText(path);  // loaded before, so this does not happen; the whole text is a safe key
  }
}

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
