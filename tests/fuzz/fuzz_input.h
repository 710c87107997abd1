// The fuzz targets' common part: libFuzzer hands bytes, autocal's readers take
// files, so each input is written to a file of the target's own first.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace autocal::fuzz {

// A file holding `data`, in a folder of this process; the same path each time.
inline std::string AsFile(const uint8_t* data, size_t size, const std::string& name) {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("autocal_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::string path = (dir / name).string();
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
