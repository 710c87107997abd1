// An enum's names, the one table that configs, results, messages and the
// command line all read and write them by. Each library defines its enums'
// tables next to the enums.
#pragma once

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

namespace autocal {

template <class E>
class Names {
 public:
  Names(std::initializer_list<std::pair<E, const char*>> names) : names_(names) {}

  // The name of `e`; "?" for a value the table lacks (a bug).
  const char* operator()(E e) const {
    for (const auto& [value, name] : names_)
      if (value == e) return name;
    return "?";
  }
  // The value named `name`; false when none is.
  bool Parse(const std::string& name, E* e) const {
    for (const auto& [value, n] : names_)
      if (name == n) {
        *e = value;
        return true;
      }
    return false;
  }
  // Every name, in the table's order.
  std::vector<std::string> List() const {
    std::vector<std::string> out;
    for (const auto& entry : names_) out.push_back(entry.second);
    return out;
  }
  // "a, b or c", for a sentence.
  std::string Sentence() const {
    std::string s;
    for (size_t i = 0; i < names_.size(); ++i)
      s += (i == 0 ? "" : i + 1 == names_.size() ? " or " : ", ") + std::string(names_[i].second);
    return s;
  }

 private:
  std::vector<std::pair<E, const char*>> names_;
};

}  // namespace autocal
