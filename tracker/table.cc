#include "tracker/table.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace autocal::tracker {

bool ReadTable(const std::string& path, const std::vector<std::string>& columns, Table* out,
               std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open the file; check the path in data.recording.";
    return false;
  }
  std::string line;
  int lineno = 0;
  std::vector<int> where;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    if (where.empty()) {
      out->header = fields;
      for (const std::string& c : columns) {
        auto it = std::find(fields.begin(), fields.end(), c);
        if (it == fields.end()) {
          std::string have;
          for (const std::string& h : fields) have += (have.empty() ? "" : ", ") + h;
          *error = path + ":" + std::to_string(lineno) + ": missing column '" + c + "' (the header has " + have + ").";
          return false;
        }
        where.push_back(static_cast<int>(it - fields.begin()));
      }
      continue;
    }
    if (fields.size() != out->header.size()) {
      *error = path + ":" + std::to_string(lineno) + ": " + std::to_string(fields.size()) +
               " fields, but the header has " + std::to_string(out->header.size()) + ".";
      return false;
    }
    std::vector<double> row;
    for (size_t k = 0; k < where.size(); ++k) {
      const std::string& f = fields[where[k]];
      size_t used = 0;
      double v = NAN;
      try {
        v = std::stod(f, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != f.size() || !std::isfinite(v)) {
        *error = path + ":" + std::to_string(lineno) + ": '" + f + "' in column " + columns[k] +
                 " is not a finite number.";
        return false;
      }
      row.push_back(v);
    }
    if (!out->rows.empty() && !(row[0] > out->rows.back()[0])) {
      *error = path + ":" + std::to_string(lineno) + ": time " + fields[where[0]] +
               " does not increase; timestamps must be strictly increasing.";
      return false;
    }
    out->rows.push_back(row);
    out->lines.push_back(lineno);
  }
  if (out->rows.empty()) {
    *error = path + ": no data rows.";
    return false;
  }
  return true;
}

bool ReadFrameTimestamps(const std::string& path, Table* table, std::string* error) {
  if (!ReadTable(path, {"t", "frame"}, table, error)) return false;
  for (size_t f = 0; f < table->rows.size(); ++f)
    if (table->rows[f][1] != static_cast<double>(f)) {
      std::ostringstream value;
      value << table->rows[f][1];
      *error = path + ":" + std::to_string(table->lines[f]) + ": frame " + value.str() + " where " +
               std::to_string(f) + " was expected; one row per frame, counting from 0.";
      return false;
    }
  return true;
}

}  // namespace autocal::tracker
