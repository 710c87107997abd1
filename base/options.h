// One table per options struct: each key of a config section with how its
// value is got and set, its bounds or names, and a line of documentation.
// Each library declares its table next to its options struct; config/ reads
// and writes YAML through it (the allowed keys with did-you-mean, parsing,
// writing), and a test checks that docs/ names every key. So a key cannot be
// known to the parser and forgotten by the writer, and no layer but the
// struct's own spells its keys. Defaults are the struct's in-class values,
// untouched when a key is absent.
#pragma once

#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "base/names.h"

namespace autocal {

template <class T>
class OptionTable {
 public:
  enum class Kind {
    kNumber,   // a finite double
    kInteger,  // an integral member within [lo, hi]
    kFlag,     // true or false
    kText,     // a string
    kChoice,   // one of `choices` (an enum, or a string from a fixed set)
    kPair,     // two doubles, written [first, second]
  };
  // A value on its way in or out, in the field its kind uses.
  struct Value {
    double number = 0, second = 0;  // kNumber; kPair's two
    long long integer = 0;          // kInteger
    bool flag = false;              // kFlag
    std::string text;               // kText; kChoice's name
  };
  struct Option {
    std::string name, doc;
    Kind kind = Kind::kNumber;
    long long lo = 0, hi = 0;          // kInteger's bounds
    std::vector<std::string> choices;  // kChoice's names
    std::function<Value(const T&)> get;
    std::function<void(T&, const Value&)> set;
  };

  // `member(T&)` returns a reference to the struct's field.
  template <class Member>
  OptionTable& Num(const char* name, Member member, const char* doc) {
    return Add(name, doc, Kind::kNumber, [member](const T& t) { return Number(Field(member, t)); },
               [member](T& t, const Value& v) { member(t) = v.number; });
  }
  template <class Member>
  OptionTable& Int(const char* name, Member member, long long lo, long long hi, const char* doc) {
    using F = std::remove_reference_t<decltype(member(std::declval<T&>()))>;
    Option& o = Add(name, doc, Kind::kInteger,
                    [member](const T& t) {
                      Value v;
                      v.integer = static_cast<long long>(Field(member, t));
                      return v;
                    },
                    [member](T& t, const Value& v) { member(t) = static_cast<F>(v.integer); })
                    .options_.back();
    o.lo = lo, o.hi = hi;
    return *this;
  }
  template <class Member>
  OptionTable& Flag(const char* name, Member member, const char* doc) {
    return Plain(name, member, doc, Kind::kFlag, &Value::flag);
  }
  template <class Member>
  OptionTable& Text(const char* name, Member member, const char* doc) {
    return Plain(name, member, doc, Kind::kText, &Value::text);
  }
  template <class Member, class E>
  OptionTable& Choice(const char* name, Member member, const Names<E>& names, const char* doc) {
    Option& o = Add(name, doc, Kind::kChoice,
                    [member, names](const T& t) {
                      Value v;
                      v.text = names(Field(member, t));
                      return v;
                    },
                    [member, names](T& t, const Value& v) { names.Parse(v.text, &member(t)); })
                    .options_.back();
    o.choices = names.List();
    return *this;
  }
  template <class First, class Second>
  OptionTable& Pair(const char* name, First first, Second second, const char* doc) {
    return Add(name, doc, Kind::kPair,
               [first, second](const T& t) {
                 Value v;
                 v.number = Field(first, t), v.second = Field(second, t);
                 return v;
               },
               [first, second](T& t, const Value& v) { first(t) = v.number, second(t) = v.second; });
  }

  const std::vector<Option>& options() const { return options_; }
  std::vector<std::string> Keys() const {
    std::vector<std::string> keys;
    for (const Option& o : options_) keys.push_back(o.name);
    return keys;
  }

 private:
  template <class Member>
  static auto Field(Member member, const T& t) {
    return member(const_cast<T&>(t));  // read only: the accessors return references
  }
  static Value Number(double d) {
    Value v;
    v.number = d;
    return v;
  }
  // A field read and written as it is, in the Value slot its kind uses.
  template <class Member, class V>
  OptionTable& Plain(const char* name, Member member, const char* doc, Kind kind, V Value::*slot) {
    return Add(name, doc, kind,
               [member, slot](const T& t) {
                 Value v;
                 v.*slot = Field(member, t);
                 return v;
               },
               [member, slot](T& t, const Value& v) { member(t) = v.*slot; });
  }
  template <class Get, class Set>
  OptionTable& Add(const char* name, const char* doc, Kind kind, Get get, Set set) {
    Option o;
    o.name = name, o.doc = doc, o.kind = kind, o.get = std::move(get), o.set = std::move(set);
    options_.push_back(std::move(o));
    return *this;
  }
  std::vector<Option> options_;
};

}  // namespace autocal
