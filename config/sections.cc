#include "config/sections.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <regex>

namespace autocal::config {

[[noreturn]] void Fail(const YAML::Node& node, const std::string& message) {
  throw ParseFailure{node.Mark(), message};
}

std::string ConfigPath(const YAML::Node& node, const std::string& what, const std::string& config_path) {
  std::filesystem::path p = String(node, what);
  if (p.empty()) Fail(node, what + " must name a file.");
  if (p.is_relative()) p = std::filesystem::path(config_path).parent_path() / p;
  return p.lexically_normal().string();
}

void CheckKeys(const YAML::Node& map, const std::string& where, const std::vector<std::string>& allowed) {
  if (!map.IsMap()) Fail(map, where + " must be a mapping of keys to values.");
  std::vector<std::string> seen;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) Fail(kv.first, "a key in " + where + " must be a plain name.");
    const std::string key = kv.first.Scalar();
    // YAML readers keep the first of two equal keys and drop the second in
    // silence: a setting written twice is an error here.
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      Fail(kv.first, "'" + key + "' appears twice in " + where + "; keep one (the first would be used silently).");
    seen.push_back(key);
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      Fail(kv.first, "unknown key '" + key + "' in " + where + DidYouMean(key, allowed) + "; allowed keys are " +
                         Join(allowed) + ".");
  }
}

double Number(const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) Fail(node, what + " must be a number.");
  const std::string text = node.Scalar();
  static const std::regex pi_expr(
      R"(^\s*([+-]?)\s*(?:([0-9]*\.?[0-9]+)\s*\*\s*)?pi\s*(?:/\s*([0-9]*\.?[0-9]+))?\s*$)");
  std::smatch m;
  double v = 0;
  if (text.size() < 64 && std::regex_match(text, m, pi_expr)) {
    v = M_PI;
    if (m[2].matched) v *= std::stod(m[2].str());
    if (m[3].matched) v /= std::stod(m[3].str());
    if (m[1].str() == "-") v = -v;
  } else {
    // std::from_chars takes no leading '+', no spaces and no hex: plain decimals.
    const char* begin = text.data() + (text.size() > 1 && text[0] == '+' ? 1 : 0);
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(begin, end, v);
    if (text.empty() || ec == std::errc::invalid_argument || ptr != end)
      Fail(node, what + " must be a number (or an angle like pi/2), not '" + text + "'.");
    // Out of range is an overflow (refused) or an underflow to a subnormal or
    // zero, which ShortestNumber can write: take strtod's value then.
    if (ec == std::errc::result_out_of_range) v = std::strtod(std::string(begin, end).c_str(), nullptr);
  }
  if (!std::isfinite(v)) Fail(node, what + " must be finite, not '" + text + "'.");
  return v;
}

long long Integer(const YAML::Node& node, const std::string& what, long long lo, long long hi) {
  const double v = Number(node, what);
  if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi))
    Fail(node, what + " must be a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) + ".");
  return static_cast<long long>(v);
}

std::string String(const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) Fail(node, what + " must be a plain string.");
  return node.Scalar();
}

bool Boolean(const YAML::Node& node, const std::string& what) {
  const std::string b = String(node, what);
  if (b != "true" && b != "false") Fail(node, what + " must be true or false, not '" + b + "'.");
  return b == "true";
}

std::vector<double> NumberList(const YAML::Node& node, const std::string& what) {
  if (!node.IsSequence()) Fail(node, what + " must be a list of numbers, e.g. [0, 0.1, 0.2].");
  std::vector<double> out;
  for (const auto& item : node) out.push_back(Number(item, what));
  if (out.empty()) Fail(node, what + " must not be empty.");
  return out;
}

std::string ShortestNumber(double v) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, ptr) : std::string("nan");
}

// The sections' tables: each library's own (base/options.h), read and
// written as YAML.

const KeyTable<solver::CalibrationOptions>& SolverKeys() {
  static const KeyTable<solver::CalibrationOptions> table(solver::CalibrationOptionTable());
  return table;
}

const KeyTable<solver::IdentifiabilityOptions>& IdentifiabilityKeys() {
  static const KeyTable<solver::IdentifiabilityOptions> table(solver::IdentifiabilityOptionTable());
  return table;
}

const KeyTable<solver::ValidationOptions>& ValidationKeys() {
  static const KeyTable<solver::ValidationOptions> table(solver::ValidationOptionTable());
  return table;
}

const KeyTable<tracker::Options>& TrackerKeys() {
  static const KeyTable<tracker::Options> table(tracker::TrackerOptionTable());
  return table;
}

const KeyTable<sim::RecordingOptions>& RecordingKeys() {
  static const KeyTable<sim::RecordingOptions> table(sim::RecordingOptionTable());
  return table;
}

const KeyTable<sim::NoiseOptions>& NoiseKeys() {
  static const KeyTable<sim::NoiseOptions> table(sim::NoiseOptionTable());
  return table;
}

const KeyTable<tracker::MotionOptions>& TrackerMotionKeys() {
  static const KeyTable<tracker::MotionOptions> table(tracker::MotionOptionTable());
  return table;
}

const KeyTable<sim::MotionSampleOptions>& MotionKeys() {
  static const KeyTable<sim::MotionSampleOptions> table(sim::MotionSampleOptionTable());
  return table;
}

const KeyTable<plan::Options>& PlanKeys() {
  static const KeyTable<plan::Options> table(plan::PlanOptionTable());
  return table;
}

const KeyTable<live::LiveOptions>& LiveKeys() {
  static const KeyTable<live::LiveOptions> table(live::LiveOptionTable());
  return table;
}

const KeyTable<live::LiveStop>& LiveStopKeys() {
  static const KeyTable<live::LiveStop> table(live::LiveStopOptionTable());
  return table;
}

const KeyTable<live::WatchOptions>& WatchKeys() {
  static const KeyTable<live::WatchOptions> table(live::WatchOptionTable());
  return table;
}

const KeyTable<live::RosRobotOptions>& RosRobotKeys() {
  static const KeyTable<live::RosRobotOptions> table(live::RosRobotOptionTable());
  return table;
}

const KeyTable<robot::SimRobotOptions>& SimRobotKeys() {
  static const KeyTable<robot::SimRobotOptions> table(robot::SimRobotOptionTable());
  return table;
}

}  // namespace autocal::config
