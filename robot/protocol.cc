#include "robot/protocol.h"

#include <cmath>

#include <nlohmann/json.hpp>

namespace autocal::robot {

namespace {

using nlohmann::json;

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

struct Bad {
  std::string what;
};

const json& Field(const json& j, const char* key) {
  if (!j.contains(key)) throw Bad{std::string("it lacks \"") + key + "\""};
  return j.at(key);
}

double Finite(const json& j, const char* key) {
  const json& v = Field(j, key);
  if (!v.is_number()) throw Bad{std::string("\"") + key + "\" must be a number"};
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw Bad{std::string("\"") + key + "\" must be finite"};
  return x;
}

long Id(const json& j) {
  const json& v = Field(j, "id");
  if (!v.is_number_integer()) throw Bad{"\"id\" must be a whole number"};
  return v.get<long>();
}

std::vector<double> Numbers(const json& j, const char* key, size_t max = 64) {
  const json& v = Field(j, key);
  if (!v.is_array()) throw Bad{std::string("\"") + key + "\" must be a list of numbers"};
  if (v.size() > max) throw Bad{std::string("\"") + key + "\" has more than 64 values"};
  std::vector<double> out;
  for (const json& x : v) {
    if (!x.is_number() || !std::isfinite(x.get<double>()))
      throw Bad{std::string("\"") + key + "\" must hold finite numbers only"};
    out.push_back(x.get<double>());
  }
  return out;
}

std::string Text(const json& j, const char* key) {
  const json& v = Field(j, key);
  if (!v.is_string()) throw Bad{std::string("\"") + key + "\" must be a string"};
  return v.get<std::string>();
}

}  // namespace

std::string Encode(const Message& message) {
  json j = std::visit(
      Overloaded{
          [](const Hello& m) {
            return json{{"type", "hello"}, {"protocol", m.protocol}, {"robot", m.robot}, {"joints", m.joints},
                        {"camera_axes", m.camera_axes}};
          },
          [](const State& m) {
            return json{{"type", "state"}, {"t", m.t}, {"joints", m.joints}, {"cameras", m.cameras},
                        {"moving", m.moving}};
          },
          [](const Move& m) {
            return json{{"type", "move"}, {"id", m.id}, {"joints", m.joints}, {"cameras", m.cameras}};
          },
          [](const Reached& m) { return json{{"type", "reached"}, {"id", m.id}}; },
          [](const Refused& m) { return json{{"type", "refused"}, {"id", m.id}, {"reason", m.reason}}; },
          [](const Ping& m) { return json{{"type", "ping"}, {"id", m.id}}; },
          [](const Pong& m) { return json{{"type", "pong"}, {"id", m.id}, {"t", m.t}}; },
          [](const ErrorMessage& m) { return json{{"type", "error"}, {"message", m.message}}; },
      },
      message);
  return j.dump();
}

bool Decode(const std::string& line, Message* message, std::string* error) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::exception&) {
    *error = "not valid JSON";
    return false;
  }
  try {
    if (!j.is_object()) throw Bad{"it is not a JSON object"};
    const std::string type = Text(j, "type");
    if (type == "hello") {
      Hello h;
      const json& p = Field(j, "protocol");
      if (!p.is_number_integer()) throw Bad{"\"protocol\" must be a whole number"};
      h.protocol = p.get<int>();
      h.robot = j.contains("robot") && j["robot"].is_string() ? j["robot"].get<std::string>() : "";
      const json& n = Field(j, "joints");
      if (!n.is_number_integer() || n.get<int>() < 1 || n.get<int>() > 64)
        throw Bad{"\"joints\" must be a whole number from 1 to 64"};
      h.joints = n.get<int>();
      if (j.contains("camera_axes")) {
        if (!j["camera_axes"].is_number_integer()) throw Bad{"\"camera_axes\" must be a whole number"};
        h.camera_axes = j["camera_axes"].get<int>();
      }
      *message = h;
    } else if (type == "state") {
      State s;
      s.t = Finite(j, "t");
      s.joints = Numbers(j, "joints");
      s.cameras = j.contains("cameras") ? Numbers(j, "cameras", 2) : std::vector<double>();
      if (j.contains("moving")) {
        if (!j["moving"].is_boolean()) throw Bad{"\"moving\" must be true or false"};
        s.moving = j["moving"].get<bool>();
      }
      *message = s;
    } else if (type == "move") {
      Move m;
      m.id = Id(j);
      m.joints = Numbers(j, "joints");
      m.cameras = j.contains("cameras") ? Numbers(j, "cameras", 2) : std::vector<double>();
      *message = m;
    } else if (type == "reached") {
      *message = Reached{Id(j)};
    } else if (type == "refused") {
      Refused r;
      r.id = Id(j);
      r.reason = j.contains("reason") && j["reason"].is_string() ? j["reason"].get<std::string>() : "";
      *message = r;
    } else if (type == "ping") {
      *message = Ping{Id(j)};
    } else if (type == "pong") {
      *message = Pong{Id(j), Finite(j, "t")};
    } else if (type == "error") {
      *message = ErrorMessage{j.contains("message") && j["message"].is_string() ? j["message"].get<std::string>() : ""};
    } else {
      throw Bad{"its type \"" + type + "\" is not one of hello, state, move, reached, refused, ping, pong, error"};
    }
  } catch (const Bad& b) {
    *error = "a protocol message, but " + b.what;
    return false;
  } catch (const json::exception& e) {
    *error = std::string("a protocol message, but malformed: ") + e.what();
    return false;
  }
  return true;
}

}  // namespace autocal::robot
