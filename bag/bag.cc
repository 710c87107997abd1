#include "bag/bag.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "bag/choose.h"
#include "bag/ros1.h"
#include "bag/ros2.h"

namespace autocal::bag {

namespace fs = std::filesystem;

bool FormatOf(const std::string& path, Format* format, std::string* error) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".bag") *format = Format::kRos1;
  else if (ext == ".db3") *format = Format::kDb3;
  else if (ext == ".mcap") *format = Format::kMcap;
  else {
    *error = path + ": not a bag autocal reads (a ROS 1 bag ends in .bag, a ROS 2 bag in .db3 or .mcap, or is a "
                    "folder of those).";
    return false;
  }
  return true;
}

bool WriteFormat(const std::string& path, const std::string& name, Format* format, std::string* error) {
  if (name.empty()) {
    if (FormatOf(path, format, error)) return true;
    *error = path + ": name the bag .bag (ROS 1), .db3 or .mcap (ROS 2), or give its format (ros1, db3 or mcap) for "
                    "a ROS 2 bag folder.";
    return false;
  }
  if (name == "ros1") *format = Format::kRos1;
  else if (name == "db3") *format = Format::kDb3;
  else if (name == "mcap") *format = Format::kMcap;
  else {
    *error = name + ": not a bag format autocal writes (ros1, db3 or mcap).";
    return false;
  }
  Format named;
  std::string ignored;
  const bool has_extension = FormatOf(path, &named, &ignored);
  if ((has_extension && named != *format) || (*format == Format::kRos1 && !has_extension)) {
    *error = path + ": " +
             (*format == Format::kRos1 ? "a ROS 1 bag is a file named *.bag"
              : *format == Format::kDb3 ? "a .db3 bag is a file named *.db3, or a folder"
                                        : "an MCAP bag is a file named *.mcap, or a folder") +
             "; change the name or the format.";
    return false;
  }
  return true;
}

std::string JoinedFiles(const std::vector<std::string>& files) {
  std::string out;
  for (const std::string& f : files) out += (out.empty() ? "" : ", ") + f;
  return out;
}

std::string ChooseTopic(const std::vector<std::string>& files, const std::map<std::string, std::string>& types,
                        const std::string& topic, const std::string& kind, const std::vector<std::string>& wanted,
                        const std::string& what, std::string* error) {
  auto is_wanted = [&](const std::string& type) {
    return std::find(wanted.begin(), wanted.end(), type) != wanted.end();
  };
  std::string name = topic;
  if (!types.count(name) && types.count(topic + "/compressed")) name = topic + "/compressed";
  const auto found = types.find(name);
  if (found != types.end() && is_wanted(found->second)) return name;
  std::string msg = JoinedFiles(files) + ": ";
  msg += found == types.end() ? "no topic " + topic : "the topic " + name + " is a " + found->second + ", not a " + what;
  std::vector<std::string> candidates;
  for (const auto& [t, type] : types)
    if (is_wanted(type)) candidates.push_back(t);
  if (candidates.empty()) {
    msg += "; the bag has no " + what + " topic at all";
  } else {
    msg += "; its " + what + " topics: ";
    for (size_t i = 0; i < candidates.size(); ++i) msg += (i ? ", " : "") + candidates[i];
  }
  *error = msg + ". Name the topic in data.recording." +
           (kind == "joint_state" ? "joint_states" : "left_image or right_image") + ".";
  return "";
}

bool Supported(Format format) { return format != Format::kRos1 || ros1::kBuilt; }

double StampSeconds(uint32_t sec, uint32_t nsec) {
  char text[32];
  std::snprintf(text, sizeof text, "%u.%09u", sec, nsec);
  return std::strtod(text, nullptr);
}

void SecondsToStamp(double t, uint32_t* sec, uint32_t* nsec) {
  const long long ns = std::llround(static_cast<long double>(t) * 1e9L);
  *sec = static_cast<uint32_t>(ns / 1000000000LL);
  *nsec = static_cast<uint32_t>(ns % 1000000000LL);
}

namespace {

// The number that ends a split file's stem ("session_12" → 12), −1 without one.
long SplitIndex(const fs::path& p) {
  const std::string stem = p.stem().string();
  size_t k = stem.size();
  while (k > 0 && std::isdigit(static_cast<unsigned char>(stem[k - 1]))) --k;
  return k == stem.size() ? -1 : std::stol(stem.substr(k));
}

}  // namespace

bool ExpandFiles(const std::vector<std::string>& given, std::vector<std::string>* files, Format* format,
                 std::string* error) {
  files->clear();
  if (given.empty()) {
    *error = "no bag file given.";
    return false;
  }
  for (const std::string& g : given) {
    std::error_code ec;
    if (fs::is_directory(g, ec)) {
      std::vector<fs::path> inside;
      for (const auto& entry : fs::directory_iterator(g, ec)) {
        const std::string ext = entry.path().extension().string();
        if (entry.is_regular_file() && (ext == ".db3" || ext == ".mcap")) inside.push_back(entry.path());
      }
      if (inside.empty()) {
        *error = g + ": a folder without a .db3 or .mcap file, so no ROS 2 bag; give the bag's folder or its files.";
        return false;
      }
      std::sort(inside.begin(), inside.end(), [](const fs::path& a, const fs::path& b) {
        return std::make_pair(SplitIndex(a), a.string()) < std::make_pair(SplitIndex(b), b.string());
      });
      for (const fs::path& p : inside) files->push_back(p.string());
      continue;
    }
    if (!fs::is_regular_file(g, ec)) {
      *error = g + ": cannot open the bag (looked for " + fs::absolute(g, ec).string() +
               "; a config's paths are relative to its own folder).";
      return false;
    }
    files->push_back(g);
  }
  for (size_t i = 0; i < files->size(); ++i) {
    Format f;
    if (!FormatOf((*files)[i], &f, error)) return false;
    if (i > 0 && f != *format) {
      *error = (*files)[i] + ": a bag's files are all of one format, and " + (*files)[0] + " is of another.";
      return false;
    }
    *format = f;
  }
  if (!Supported(*format)) {
    *error = files->front() + ": this autocal was built without ROS 1 bag support; install librosbag-storage-dev "
                              "and libsensor-msgs-dev (./dev.sh does) and build again.";
    return false;
  }
  return true;
}

bool ReadInfo(const std::vector<std::string>& given, Info* info, std::string* error) {
  std::vector<std::string> files;
  Format format;
  if (!ExpandFiles(given, &files, &format, error)) return false;
  if (format == Format::kRos1) return ros1::ReadInfo(files, info, error);
  return ros2::ReadInfo(files, format, info, error);
}

std::unique_ptr<TopicReader> OpenTopic(const std::vector<std::string>& given, const std::string& topic,
                                       const std::string& kind, std::string* error) {
  std::vector<std::string> files;
  Format format;
  if (!ExpandFiles(given, &files, &format, error)) return nullptr;
  if (format == Format::kRos1) return ros1::OpenTopic(files, topic, kind, error);
  return ros2::OpenTopic(files, format, topic, kind, error);
}

std::unique_ptr<Writer> CreateWriter(const std::string& path, Format format, std::string* error) {
  if (format != Format::kRos1) return ros2::CreateWriter(path, format, error);
  if (!Supported(format)) {
    *error = path + ": this autocal was built without ROS 1 bag support; install librosbag-storage-dev and "
                    "libsensor-msgs-dev (./dev.sh does) and build again.";
    return nullptr;
  }
  return ros1::CreateWriter(path, error);
}

}  // namespace autocal::bag
