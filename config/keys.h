// One table per options struct: the keys of a config section, each with how it
// is read, how it is written and a line of documentation. The same table
// drives the allowed-keys check (with did-you-mean), parsing, defaults (the
// struct's own in-class values, untouched when a key is absent), writing, and
// the test that docs/CONFIG.md names every key, so a key cannot be known to
// the parser and forgotten by the writer.
//
// Internal to config/: the readers throw ParseFailure, which the loaders turn
// into an InputError (file:line:column and one sentence).
#pragma once

#include <cctype>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "config/error.h"

namespace autocal::config {

struct ParseFailure {
  YAML::Mark mark;
  std::string message;
};

[[noreturn]] void Fail(const YAML::Node& node, const std::string& message);

std::string Join(const std::vector<std::string>& words);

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

template <class T>
class KeyTable {
 public:
  struct Key {
    std::string name, doc;
    std::function<void(const YAML::Node& value, const std::string& what, T* target)> read;
    std::function<void(YAML::Emitter& out, const T& source)> write;  // the value only
  };

  // A double member; `get(T&)` returns a reference to it.
  template <class Get>
  KeyTable& Num(const char* name, Get get, const char* doc) {
    return Add(name, doc, [get](const YAML::Node& n, const std::string& what, T* t) { get(*t) = Number(n, what); },
               [get](YAML::Emitter& out, const T& t) { out << ShortestNumber(get(const_cast<T&>(t))); });
  }
  // An integral member (int, unsigned, uint64_t …) within [lo, hi].
  template <class Get>
  KeyTable& Int(const char* name, Get get, long long lo, long long hi, const char* doc) {
    using F = std::remove_reference_t<decltype(get(std::declval<T&>()))>;
    return Add(name, doc,
               [get, lo, hi](const YAML::Node& n, const std::string& what, T* t) {
                 get(*t) = static_cast<F>(Integer(n, what, lo, hi));
               },
               [get](YAML::Emitter& out, const T& t) {
                 out << std::to_string(static_cast<long long>(get(const_cast<T&>(t))));
               });
  }
  template <class Get>
  KeyTable& Flag(const char* name, Get get, const char* doc) {
    return Add(name, doc, [get](const YAML::Node& n, const std::string& what, T* t) { get(*t) = Boolean(n, what); },
               [get](YAML::Emitter& out, const T& t) { out << (get(const_cast<T&>(t)) ? "true" : "false"); });
  }
  // A string member (a URL, a device).
  template <class Get>
  KeyTable& Text(const char* name, Get get, const char* doc) {
    return Add(name, doc, [get](const YAML::Node& n, const std::string& what, T* t) { get(*t) = String(n, what); },
               [get](YAML::Emitter& out, const T& t) { out << get(const_cast<T&>(t)); });
  }
  // One of named values (an enum, or a string from a fixed set).
  template <class Get, class V>
  KeyTable& Choice(const char* name, Get get, std::vector<std::pair<std::string, V>> choices, const char* doc) {
    std::vector<std::string> names;
    for (const auto& c : choices) names.push_back(c.first);
    return Add(
        name, doc,
        [get, choices, names](const YAML::Node& n, const std::string& what, T* t) {
          const std::string v = String(n, what);
          for (const auto& c : choices)
            if (c.first == v) {
              get(*t) = c.second;
              return;
            }
          Fail(n, what + " must be one of " + Join(names) + DidYouMean(v, names) + ", not '" + v + "'.");
        },
        [get, choices](YAML::Emitter& out, const T& t) {
          for (const auto& c : choices)
            if (c.second == get(const_cast<T&>(t))) {
              out << c.first;
              return;
            }
          out << YAML::Null;
        });
  }
  // Two double members written as one [a, b] list.
  template <class GetA, class GetB>
  KeyTable& Pair(const char* name, GetA a, GetB b, const char* doc) {
    return Add(
        name, doc,
        [a, b](const YAML::Node& n, const std::string& what, T* t) {
          const std::vector<double> v = NumberList(n, what);
          if (v.size() != 2) Fail(n, what + " must be a list of two numbers, [first, second].");
          a(*t) = v[0];
          b(*t) = v[1];
        },
        [a, b](YAML::Emitter& out, const T& t) {
          out << YAML::Flow << YAML::BeginSeq << ShortestNumber(a(const_cast<T&>(t)))
              << ShortestNumber(b(const_cast<T&>(t))) << YAML::EndSeq;
        });
  }

  const std::vector<Key>& keys() const { return keys_; }
  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const Key& k : keys_) names.push_back(k.name);
    return names;
  }

  // Reads the keys present in `map` (`where` names the section, e.g.
  // "tracker"); `extra` keys are allowed too and left to the caller.
  void Read(const YAML::Node& map, const std::string& where, T* out, const std::vector<std::string>& extra = {}) const {
    std::vector<std::string> allowed = Names();
    allowed.insert(allowed.end(), extra.begin(), extra.end());
    CheckKeys(map, where, allowed);
    for (const Key& k : keys_)
      if (map[k.name]) k.read(map[k.name], where + "." + k.name, out);
  }
  // Read, then the struct's own IsValid; a failure is placed at the key its
  // sentence starts with, or at the section.
  void ReadValid(const YAML::Node& map, const std::string& where, T* out,
                 const std::vector<std::string>& extra = {}) const {
    Read(map, where, out, extra);
    std::string error;
    if (out->IsValid(&error)) return;
    for (const Key& k : keys_)
      if (map[k.name] && error.compare(0, k.name.size(), k.name) == 0 &&
          (error.size() == k.name.size() || !(std::isalnum(static_cast<unsigned char>(error[k.name.size()])) ||
                                              error[k.name.size()] == '_')))
        Fail(map[k.name], where + "." + error + ".");
    Fail(map, where + " settings: " + error + ".");
  }
  // Every key with its value, as a block mapping (WriteKeys: without the
  // BeginMap/EndMap, for a caller that adds keys of its own).
  void Write(YAML::Emitter& out, const T& value) const {
    out << YAML::BeginMap;
    WriteKeys(out, value);
    out << YAML::EndMap;
  }
  void WriteKeys(YAML::Emitter& out, const T& value) const {
    for (const Key& k : keys_) {
      out << YAML::Key << k.name << YAML::Value;
      k.write(out, value);
    }
  }

 private:
  template <class R, class W>
  KeyTable& Add(const char* name, const char* doc, R read, W write) {
    keys_.push_back({name, doc, std::move(read), std::move(write)});
    return *this;
  }
  std::vector<Key> keys_;
};

}  // namespace autocal::config
