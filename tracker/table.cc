#include "tracker/table.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

namespace autocal::tracker {

namespace {

// A field as a number the way std::stod reads it whole (leading blanks, a
// sign, hex, inf and nan included), by std::from_chars where it can: a joint
// log has hundreds of thousands of fields, and a stringstream and stod per
// field were a fifth of `autocal track`'s set-up.
bool ParseNumber(std::string_view f, double* v) {
  std::string_view s = f;
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  if (!s.empty() && s.front() == '+' && s.size() > 1 && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  if (ec == std::errc() && end == s.data() + s.size()) return true;
  const std::string copy(f);
  char* stop = nullptr;
  errno = 0;
  *v = std::strtod(copy.c_str(), &stop);
  return !copy.empty() && stop == copy.c_str() + copy.size() && errno != ERANGE;
}

}  // namespace

std::string CannotOpen(const std::string& path, const std::string& what) {
  std::error_code ec;
  const std::filesystem::path full = std::filesystem::absolute(path, ec).lexically_normal();
  std::string where = ec ? path : full.string();
  return path + ": cannot open " + what + " (looked for " + where +
         "; the paths in a config are relative to the config's own folder).";
}

bool ReadTable(const std::string& path, const std::vector<std::string>& columns, Table* out,
               std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = CannotOpen(path, "the file");
    return false;
  }
  std::ostringstream whole;
  whole << in.rdbuf();
  const std::string text = whole.str();
  int lineno = 0;
  std::vector<int> where;
  std::vector<std::string_view> fields;
  for (size_t at = 0; at < text.size();) {
    size_t eol = text.find('\n', at);
    if (eol == std::string::npos) eol = text.size();
    std::string_view line(text.data() + at, eol - at);
    at = eol + 1;
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line[0] == '#') continue;
    // Fields as std::getline on ',' gives them: a trailing comma adds none.
    fields.clear();
    for (size_t b = 0; b < line.size();) {
      size_t e = line.find(',', b);
      if (e == std::string_view::npos) e = line.size();
      fields.push_back(line.substr(b, e - b));
      b = e + 1;
    }
    if (where.empty()) {
      out->header.assign(fields.begin(), fields.end());
      for (const std::string& c : columns) {
        auto it = std::find(out->header.begin(), out->header.end(), c);
        if (it == out->header.end()) {
          std::string have;
          for (const std::string& h : out->header) have += (have.empty() ? "" : ", ") + h;
          *error = path + ":" + std::to_string(lineno) + ": missing column '" + c + "' (the header has " + have + ").";
          return false;
        }
        where.push_back(static_cast<int>(it - out->header.begin()));
      }
      continue;
    }
    if (fields.size() != out->header.size()) {
      *error = path + ":" + std::to_string(lineno) + ": " + std::to_string(fields.size()) +
               " fields, but the header has " + std::to_string(out->header.size()) + ".";
      return false;
    }
    std::vector<double> row(where.size());
    for (size_t k = 0; k < where.size(); ++k) {
      const std::string_view f = fields[where[k]];
      if (!ParseNumber(f, &row[k]) || !std::isfinite(row[k])) {
        *error = path + ":" + std::to_string(lineno) + ": '" + std::string(f) + "' in column " + columns[k] +
                 " is not a finite number.";
        return false;
      }
    }
    if (!out->rows.empty() && !(row[0] > out->rows.back()[0])) {
      *error = path + ":" + std::to_string(lineno) + ": time " + std::string(fields[where[0]]) +
               " does not increase; timestamps must be strictly increasing.";
      return false;
    }
    out->rows.push_back(std::move(row));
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
