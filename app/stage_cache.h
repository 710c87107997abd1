// Reuse of finished stages of `autocal run`: a stage's key is a hash of its
// inputs (config text, input files' sizes and times, the autocal binary's); a
// stage whose stamp in <out>/.stages/ holds the same key is not redone.
#pragma once

#include <string>
#include <vector>

namespace autocal::app {

class StageCache {
 public:
  StageCache(std::string out_dir, bool fresh) : dir_(std::move(out_dir) + "/.stages"), fresh_(fresh) {}
  // True when `stage` finished before with this key (and --fresh was not given).
  bool Done(const std::string& stage, const std::string& key) const;
  // Records that `stage` finished with this key; false with `error` on failure.
  bool Finish(const std::string& stage, const std::string& key, std::string* error) const;
  // Forgets a stage (its outputs are about to change).
  void Forget(const std::string& stage) const;

 private:
  std::string dir_;
  bool fresh_;
};

// A key over text and files: each file contributes its path, size and
// modification time (a missing file contributes that fact).
std::string StageKey(const std::vector<std::string>& texts, const std::vector<std::string>& files);

// A file's whole text ("" when it cannot be read).
std::string ReadText(const std::string& path);
// The named top-level sections of a YAML file, re-emitted: a stage key that
// ignores the sections (and comments) the stage does not read.
std::string SectionsText(const std::string& path, const std::vector<std::string>& sections);

}  // namespace autocal::app
