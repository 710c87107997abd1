// Numeric CSV tables with a time column: the joint log and frame timestamps.
#pragma once

#include <string>
#include <vector>

namespace autocal::tracker {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;  // the requested columns, in the requested order
  std::vector<int> lines;                 // the file line of each row, for messages
};

// Reads the named columns (any order in the file, others ignored) of a comma
// separated file with one header row; '#' starts a comment line. The first
// requested column is a time that must increase strictly. Every value must be
// a finite number. On failure returns false with one sentence naming file:line.
bool ReadTable(const std::string& path, const std::vector<std::string>& columns, Table* out, std::string* error);

// A file that cannot be opened, said so that the user sees where autocal
// looked: "joints.csv: cannot open the file (looked for /home/me/joints.csv;
// a config's paths are relative to its own folder)".
std::string CannotOpen(const std::string& path, const std::string& what);

// A frame-timestamp CSV: columns t,frame, one row per frame, frames counting
// 0, 1, 2, … .
bool ReadFrameTimestamps(const std::string& path, Table* table, std::string* error);

}  // namespace autocal::tracker
