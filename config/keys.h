// The YAML side of the option tables (base/options.h): each library declares
// its options' keys next to its options struct, and config/ reads and writes
// them here: the allowed-keys check (with did-you-mean), parsing, writing.
//
// Internal to config/: the readers throw ParseFailure, which the loaders turn
// into an InputError (file:line:column and one sentence).
#pragma once

#include <algorithm>
#include <cctype>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "base/options.h"
#include "config/error.h"

namespace autocal::config {

struct ParseFailure {
  YAML::Mark mark;
  std::string message;
};

[[noreturn]] void Fail(const YAML::Node& node, const std::string& message);

// Runs `parse` over a loaded document, turning a Fail (or yaml-cpp's own
// exception, its message after `yaml_prefix`) into `error` at its line and
// column in `path`; false then.
template <class Parse>
bool ParseReporting(const std::string& path, const std::string& yaml_prefix, InputError* error, Parse parse) {
  try {
    parse();
  } catch (const ParseFailure& f) {
    *error = {path, f.mark.line + 1, f.mark.column + 1, f.message};
    if (f.mark.line < 0) error->line = error->column = 0;
    return false;
  } catch (const YAML::Exception& ex) {
    *error = {path, ex.mark.line + 1, ex.mark.column + 1, yaml_prefix + ex.msg + "."};
    return false;
  }
  return true;
}

// A path the config names, resolved against the config's folder
// (`config_path` is the config file's path).
std::string ConfigPath(const YAML::Node& node, const std::string& what, const std::string& config_path);

// Every key of `map` must be one of `allowed`; `map` must be a mapping.
void CheckKeys(const YAML::Node& map, const std::string& where, const std::vector<std::string>& allowed);

// A finite number, or an angle written as "pi/2", "-pi/4", "2*pi/3".
double Number(const YAML::Node& node, const std::string& what);
// A whole number in [lo, hi].
long long Integer(const YAML::Node& node, const std::string& what, long long lo, long long hi);
std::string String(const YAML::Node& node, const std::string& what);
bool Boolean(const YAML::Node& node, const std::string& what);
// A non-empty list of numbers.
std::vector<double> NumberList(const YAML::Node& node, const std::string& what);

// The shortest decimal that reads back as exactly `v` (0.298, not
// 0.29799999999999999); "nan"/"inf" never occur in a config (Number refuses them).
std::string ShortestNumber(double v);

// A section's keys in YAML: an options struct's table (base/options.h) read
// and written.
template <class T>
class KeyTable {
 public:
  explicit KeyTable(const OptionTable<T>& table) : table_(table) {}

  std::vector<std::string> Names() const { return table_.Keys(); }

  // Reads the keys present in `map` (`where` names the section, e.g.
  // "tracker"); `extra` keys are allowed too and left to the caller.
  void Read(const YAML::Node& map, const std::string& where, T* out, const std::vector<std::string>& extra = {}) const {
    std::vector<std::string> allowed = Names();
    allowed.insert(allowed.end(), extra.begin(), extra.end());
    CheckKeys(map, where, allowed);
    // A key of the table named in `extra` too is the caller's to read (one
    // that may take another form, such as live.robot).
    for (const auto& o : table_.options())
      if (map[o.name] && std::find(extra.begin(), extra.end(), o.name) == extra.end())
        o.set(*out, ReadValue(map[o.name], where + "." + o.name, o));
  }
  // Read, then the struct's own IsValid; a failure is placed at the key its
  // sentence starts with, or at the section.
  void ReadValid(const YAML::Node& map, const std::string& where, T* out,
                 const std::vector<std::string>& extra = {}) const {
    Read(map, where, out, extra);
    std::string error;
    if (out->IsValid(&error)) return;
    for (const auto& o : table_.options())
      if (map[o.name] && error.compare(0, o.name.size(), o.name) == 0 &&
          (error.size() == o.name.size() || !(std::isalnum(static_cast<unsigned char>(error[o.name.size()])) ||
                                              error[o.name.size()] == '_')))
        Fail(map[o.name], where + "." + error + ".");
    Fail(map, where + " settings: " + error + ".");
  }
  // Every key with its value, as a block mapping (WriteKeys: without the
  // BeginMap/EndMap, for a caller that adds keys of its own).
  void Write(YAML::Emitter& out, const T& value) const {
    out << YAML::BeginMap;
    WriteKeys(out, value);
    out << YAML::EndMap;
  }
  void WriteKeys(YAML::Emitter& out, const T& value, const std::vector<std::string>& except = {}) const {
    for (const auto& o : table_.options()) {
      if (std::find(except.begin(), except.end(), o.name) != except.end()) continue;
      out << YAML::Key << o.name << YAML::Value;
      WriteValue(out, o, o.get(value));
    }
  }

 private:
  using Option = typename OptionTable<T>::Option;
  using Kind = typename OptionTable<T>::Kind;
  using Value = typename OptionTable<T>::Value;

  static Value ReadValue(const YAML::Node& n, const std::string& what, const Option& o) {
    Value v;
    switch (o.kind) {
      case Kind::kNumber: v.number = Number(n, what); break;
      case Kind::kInteger: v.integer = Integer(n, what, o.lo, o.hi); break;
      case Kind::kFlag: v.flag = Boolean(n, what); break;
      case Kind::kText: v.text = String(n, what); break;
      case Kind::kChoice:
        v.text = String(n, what);
        if (std::find(o.choices.begin(), o.choices.end(), v.text) == o.choices.end())
          Fail(n, what + " must be one of " + Join(o.choices) + DidYouMean(v.text, o.choices) + ", not '" + v.text +
                      "'.");
        break;
      case Kind::kPair: {
        const std::vector<double> pair = NumberList(n, what);
        if (pair.size() != 2) Fail(n, what + " must be a list of two numbers, [first, second].");
        v.number = pair[0], v.second = pair[1];
        break;
      }
    }
    return v;
  }
  static void WriteValue(YAML::Emitter& out, const Option& o, const Value& v) {
    switch (o.kind) {
      case Kind::kNumber: out << ShortestNumber(v.number); break;
      case Kind::kInteger: out << std::to_string(v.integer); break;
      case Kind::kFlag: out << (v.flag ? "true" : "false"); break;
      case Kind::kText: out << v.text; break;
      case Kind::kChoice:
        if (v.text == "?") out << YAML::Null;
        else out << v.text;
        break;
      case Kind::kPair:
        out << YAML::Flow << YAML::BeginSeq << ShortestNumber(v.number) << ShortestNumber(v.second) << YAML::EndSeq;
        break;
    }
  }
  const OptionTable<T>& table_;
};

}  // namespace autocal::config
