// The fuzz targets' common part: libFuzzer hands bytes, autocal's readers take
// files, so each input is written to a file of the target's own first.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include <unistd.h>

namespace autocal::fuzz {

// A folder of this process, removed when it exits (libFuzzer ends a timed
// run with exit(), so static objects are destroyed).
class ScratchFolder {
 public:
  ScratchFolder()
      : path_(std::filesystem::temp_directory_path() / ("autocal_fuzz_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// A file holding `data`, in the scratch folder; the same path each time.
inline std::string AsFile(const uint8_t* data, size_t size, const std::string& name) {
  static const ScratchFolder dir;
  const std::string path = (dir.path() / name).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                               static_cast<std::streamsize>(size));
  return path;
}

// A property that must hold on every input; a violation is a crash the
// fuzzer keeps.
#define AUTOCAL_FUZZ_ASSERT(condition, what)                             \
  do {                                                                   \
    if (!(condition)) {                                                  \
      std::fprintf(stderr, "fuzz property failed: %s: %s\n", #condition, \
                   std::string(what).c_str());                           \
      std::abort();                                                      \
    }                                                                    \
  } while (false)

}  // namespace autocal::fuzz
