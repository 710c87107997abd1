// Errors in user input: a file, a place in it, and one sentence saying what is
// wrong and how to fix it. Printed as "file:line:column: message".
#pragma once

#include <string>
#include <vector>

namespace autocal::config {

struct InputError {
  std::string file;
  int line = 0;    // 1-based; 0 when the error concerns the whole file
  int column = 0;  // 1-based; 0 when unknown
  std::string message;

  std::string Format() const;
};

// Levenshtein distance, for did-you-mean hints.
int EditDistance(const std::string& a, const std::string& b);
// " (did you mean 'x'?)" for the closest candidate within a small distance, or "".
std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates);

// The words with `separator` between them ("a, b, c").
std::string Join(const std::vector<std::string>& words, const std::string& separator = ", ");

// Writes `contents` to `path` atomically: a temporary file in the same folder,
// flushed, then renamed over the target. Returns false with `error` set.
bool WriteFileAtomically(const std::string& path, const std::string& contents, std::string* error);

}  // namespace autocal::config
