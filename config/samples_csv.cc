#include "config/samples_csv.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <limits>
#include <sstream>

namespace autocal::config {

std::vector<std::string> PointNames(const model::RigLayout& layout) {
  std::vector<std::string> names{"tip"};
  names.insert(names.end(), layout.points.begin(), layout.points.end());
  return names;
}

const std::string& PointLabel(const model::RigLayout& layout, int target) {
  static const std::string tip = "tip";
  return target > 0 && target < layout.NumPoints() ? layout.points[target - 1] : tip;
}

// The columns after the image columns that say what a row saw: point (with
// rig.points) and arm (with rig.arms), and a row's fields for them.
std::string TargetColumns(const model::RigLayout& layout) {
  return std::string(layout.NumPoints() > 1 ? ",point" : "") + (layout.NumArms() > 1 ? ",arm" : "");
}
std::string TargetFields(const model::RigLayout& layout, int target) {
  std::string out;
  if (layout.NumPoints() > 1) out += "," + PointLabel(layout, target);
  if (layout.NumArms() > 1) out += "," + layout.ArmName(layout.TargetArm(target));
  return out;
}

std::vector<std::string> SampleColumns(const model::RigLayout& layout) {
  std::vector<std::string> cols = layout.ReadingNames();
  cols.push_back("u_left");
  if (layout.left.dimensions == 2) cols.push_back("v_left");
  cols.push_back("u_right");
  if (layout.right.dimensions == 2) cols.push_back("v_right");
  return cols;
}

const std::vector<std::string>& ExtraSampleColumns() {
  static const std::vector<std::string> extra{
      "t",        "configuration", "detections", "spread_left", "spread_right", "quality_left", "quality_right",
      "t_begin",  "t_end",         "visible_left", "visible_right",  // truth_samples.csv of a simulated recording
      "pose",     "recording",     "group",  "point", "arm", "sigma", "move",
      // a plan's (autocal plan): where the nominal rig puts the tip
      "expected_u_left", "expected_v_left", "expected_u_right", "expected_v_right"};
  return extra;
}

bool IsExtraSampleColumn(const std::string& name) {
  const auto& extra = ExtraSampleColumns();
  return name.compare(0, 2, "x_") == 0 || std::find(extra.begin(), extra.end(), name) != extra.end();
}

namespace {

// Why a header column is not one this rig reads, or "" when it is.
std::string ForeignColumn(const std::string& name, const model::RigLayout& layout,
                          const std::vector<std::string>& all) {
  if (std::find(all.begin(), all.end(), name) != all.end() || IsExtraSampleColumn(name)) return "";
  const int n = layout.NumJoints();
  if (name.compare(0, 6, "joint_") == 0)
    return "column '" + name + "' is not a reading of this rig, which has " + std::to_string(n) + " joints (joint_1" +
           (n > 1 ? " … joint_" + std::to_string(n) : std::string()) +
           "); remove the column, or give the rig the joints it names (rig.arm).";
  for (const char* cam : {"left", "right"})
    if (name == std::string("v_") + cam)
      return "column '" + name + "' is not read for this rig: its " + cam +
             " camera is one-dimensional (dimensions: 1) and measures u only; remove the column or make the camera "
             "two-dimensional.";
  std::vector<std::string> known = all;
  known.insert(known.end(), ExtraSampleColumns().begin(), ExtraSampleColumns().end());
  return "unknown column '" + name + "'" + DidYouMean(name, known) + "; a samples file holds " + [&] {
    std::string s;
    for (const auto& c : all) s += (s.empty() ? "" : ",") + c;
    return s;
  }() + ", optionally the extra columns of docs/FORMATS.md, and the user's own columns named x_….";
}

std::vector<std::string> SplitRow(const std::string& line, std::vector<int>* starts) {
  std::vector<std::string> fields;
  size_t begin = 0;
  while (true) {
    const size_t comma = line.find(',', begin);
    std::string f = line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    // Trim spaces (and a CR from Windows line ends).
    size_t a = 0, b = f.size();
    while (a < b && (f[a] == ' ' || f[a] == '\t')) ++a;
    while (b > a && (f[b - 1] == ' ' || f[b - 1] == '\t' || f[b - 1] == '\r')) --b;
    if (starts) starts->push_back(static_cast<int>(begin + a) + 1);
    fields.push_back(f.substr(a, b - a));
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return fields;
}

}  // namespace

namespace {

// A problem at a line and column of the file.
struct Problem {
  int line = 0, column = 0;
  std::string message;
};

// The next line that is neither blank nor a comment; false at the end.
bool NextRow(std::istream& in, std::string* line, int* lineno) {
  while (std::getline(in, *line)) {
    ++*lineno;
    const size_t first = line->find_first_not_of(" \t\r");
    if (first != std::string::npos && (*line)[first] != '#') return true;
  }
  return false;
}

// A field as a finite number, or why it is not one.
std::string FiniteNumber(const std::string& f, const std::string& column, double* x) {
  size_t used = 0;
  try {
    *x = std::stod(f, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (f.empty() || used != f.size()) return "'" + f + "' in column " + column + " is not a number.";
  if (!std::isfinite(*x)) return "column " + column + " holds " + f + "; remove the row or give a finite value.";
  return "";
}

// The index of the rig's point (rig.points) a row names, by name or by its
// index; −1 when it names none.
int PointIndex(const std::string& name, const std::vector<std::string>& point_names) {
  const auto it = std::find(point_names.begin(), point_names.end(), name);
  if (it != point_names.end()) return static_cast<int>(it - point_names.begin());
  size_t used = 0;
  int k = -1;
  try {
    k = std::stoi(name, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  return name.empty() || used != name.size() || k < 0 || k >= static_cast<int>(point_names.size()) ? -1 : k;
}

// A samples file's columns as one rig reads them: the header checked, then
// each row turned into a sample.
class SamplesReader {
 public:
  SamplesReader(const model::RigLayout& layout, bool readings_only)
      : layout_(layout), readings_only_(readings_only), point_names_(PointNames(layout)) {}

  // The header row at `line`; false with `problem` set.
  bool Header(const std::string& row, int line, Problem* problem) {
    std::vector<int> cols;
    header_ = SplitRow(row, &cols);
    for (size_t i = 0; i < header_.size(); ++i) {
      if (header_[i].empty()) return Fail(line, cols[i], "empty column name in the header.", problem);
      if (!index_.emplace(header_[i], static_cast<int>(i)).second)
        return Fail(line, cols[i], "column '" + header_[i] + "' appears twice in the header.", problem);
    }
    const std::vector<std::string> all = SampleColumns(layout_);
    for (size_t i = 0; i < header_.size(); ++i) {
      const std::string why = ForeignColumn(header_[i], layout_, all);
      if (!why.empty()) return Fail(line, cols[i], why, problem);
    }
    needed_ = all;
    if (readings_only_) needed_.resize(layout_.NumReadings());
    for (const std::string& name : needed_) {
      const auto it = index_.find(name);
      // Cameras fixed by pose have no axes: their readings are 0 when absent.
      if (it == index_.end() && layout_.fixed_cameras && (name == "cam_right" || name == "cam_left")) {
        where_.push_back(-1);
        continue;
      }
      if (it == index_.end() && index_.count("expected_" + name))
        return Fail(line, 1,
                    "this is a plan (autocal plan), not measured samples: its expected_" + name +
                        " column is where the nominal rig puts the tip, and calibrating on it would only give the "
                        "nominal rig back; visit its configurations and track them, or simulate them with "
                        "data.simulate.configurations.",
                    problem);
      if (it == index_.end())
        return Fail(line, 1,
                    "missing column '" + name + "'" + DidYouMean(name, header_) + "; a rig with " +
                        std::to_string(layout_.NumJoints()) + " joints needs the columns " + Join(needed_, ",") + ".",
                    problem);
      where_.push_back(it->second);
    }
    return true;
  }

  // One row at `line` as a sample; false with `problem` set.
  bool Row(const std::string& row, int line, model::Sample* s, Problem* problem) const {
    std::vector<int> cols;
    const std::vector<std::string> fields = SplitRow(row, &cols);
    if (fields.size() != header_.size())
      return Fail(line, 1,
                  "this row has " + std::to_string(fields.size()) + " fields but the header has " +
                      std::to_string(header_.size()) + "; every row needs one value per column.",
                  problem);
    // The column `name`'s field as a number: false (with `problem`) when it
    // is not one.
    auto number = [&](int c, const std::string& name, double* x) {
      const std::string why = FiniteNumber(fields[c], name, x);
      return why.empty() || Fail(line, cols[c], why, problem);
    };
    std::vector<double> v(needed_.size());
    for (size_t k = 0; k < needed_.size(); ++k)
      if (where_[k] >= 0 && !number(where_[k], needed_[k], &v[k])) return false;  // an absent camera reading: 0
    const int n = layout_.NumJoints();
    if (layout_.fixed_cameras && (v[n] != 0 || v[n + 1] != 0))
      return Fail(line, cols[where_[v[n] != 0 ? n : n + 1]],
                  "the rig's cameras are fixed (they have poses, no axes), so cam_right and cam_left must be 0; "
                  "remove the columns, or give the rig a head (rig.head) if the cameras turn.",
                  problem);
    *s = model::Sample();
    if (const int c = Column("point"); c >= 0) {
      // Which marker the row saw (rig.points); 0 (the tip) without the column.
      s->point = PointIndex(fields[c], point_names_);
      if (s->point < 0)
        return Fail(line, cols[c],
                    "'" + fields[c] + "' in column point is not a point of this rig" +
                        DidYouMean(fields[c], point_names_) + "; it has " + Join(point_names_) +
                        " (rig.points), or their indices from 0.",
                    problem);
    }
    if (const int c = Column("arm"); c >= 0 && layout_.NumArms() > 1) {
      // Which arm (rig.arms) the row is of: its tip, or a point on it.
      const int arm = layout_.FindArm(fields[c]);
      if (arm < 0) {
        std::vector<std::string> names;
        for (int a = 0; a < layout_.NumArms(); ++a) names.push_back(layout_.ArmName(a));
        return Fail(line, cols[c],
                    "'" + fields[c] + "' in column arm is not an arm of this rig" + DidYouMean(fields[c], names) +
                        "; it has " + Join(names) + " (rig.arms).",
                    problem);
      }
      if (s->point == 0) s->point = layout_.ArmTip(arm);
      else if (layout_.TargetArm(s->point) != arm)
        return Fail(line, cols[c],
                    "point " + point_names_[s->point] + " is on arm " + layout_.ArmName(layout_.TargetArm(s->point)) +
                        " (rig.points), but this row says arm " + fields[c] + ".",
                    problem);
    }
    s->readings = Eigen::Map<const Eigen::VectorXd>(v.data(), layout_.NumReadings());
    if (const int c = Column("t"); c >= 0) {
      if (!number(c, "t", &s->t)) return false;
      // A settled configuration's row (configuration ≥ 0) holds the medians
      // of its readings, better than the log at any one time: its t is only
      // kept, as the tracker keeps it untimed.
      double configuration = -1;
      const int k = Column("configuration");
      if (k >= 0 && FiniteNumber(fields[k], "configuration", &configuration).empty() && configuration >= 0)
        s->t = std::numeric_limits<double>::quiet_NaN();
    }
    if (readings_only_) return true;
    if (const int c = Column("sigma"); c >= 0) {
      if (!number(c, "sigma", &s->sigma)) return false;
      if (!(s->sigma > 0))
        return Fail(line, cols[c],
                    "column sigma holds " + fields[c] + "; a sample's noise estimate is a positive number of pixels.",
                    problem);
    }
    if (const int c = Column("move"); c >= 0) {
      double move = -1;
      if (!number(c, "move", &move)) return false;
      if (!(move >= -1 && move == std::floor(move) && move < 1e9))
        return Fail(line, cols[c],
                    "column move holds " + fields[c] +
                        "; it is the index of a moving-arm sample's move (an integer from 0), or −1 for a settled one.",
                    problem);
      s->move = static_cast<int>(move);
    }
    int k = n + 2;
    s->u_left = v[k++];
    if (layout_.left.dimensions == 2) s->v_left = v[k++];
    s->u_right = v[k++];
    if (layout_.right.dimensions == 2) s->v_right = v[k++];
    return true;
  }

 private:
  static bool Fail(int line, int column, const std::string& message, Problem* problem) {
    *problem = {line, column, message};
    return false;
  }
  // The header's index of a column, or −1.
  int Column(const std::string& name) const {
    const auto it = index_.find(name);
    return it == index_.end() ? -1 : it->second;
  }

  const model::RigLayout& layout_;
  const bool readings_only_;
  const std::vector<std::string> point_names_;
  std::vector<std::string> header_;
  std::map<std::string, int> index_;
  std::vector<std::string> needed_;  // the rig's columns, in the rig's order
  std::vector<int> where_;           // each one's index in the header (−1: an absent fixed camera's reading)
};

}  // namespace

bool ReadSamplesCsv(const std::string& path, const model::RigLayout& layout, std::vector<model::Sample>* samples,
                    InputError* error, bool readings_only) {
  auto fail = [&](const Problem& p) {
    *error = {path, p.line, p.column, p.message};
    return false;
  };
  std::ifstream in(path);
  if (!in) {
    std::error_code ec;
    const std::string full = std::filesystem::absolute(path, ec).lexically_normal().string();
    return fail({0, 0, "cannot open the samples file (looked for " + (ec ? path : full) +
                           "; the paths in a config are relative to the config's own folder)."});
  }
  std::string line;
  int lineno = 0;
  if (!NextRow(in, &line, &lineno))
    return fail({0, 0, "the samples file is empty; it needs a header row (" + SampleColumns(layout).front() +
                           ", …) and one row per configuration."});
  SamplesReader reader(layout, readings_only);
  Problem problem;
  if (!reader.Header(line, lineno, &problem)) return fail(problem);
  samples->clear();
  while (NextRow(in, &line, &lineno)) {
    model::Sample s;
    if (!reader.Row(line, lineno, &s, &problem)) return fail(problem);
    samples->push_back(std::move(s));
  }
  if (samples->empty())
    return fail({lineno, 0, "the samples file has a header but no rows; add one row per configuration."});
  model::WeightBySigma(samples);
  return true;
}

bool ReadSampleColumn(const std::string& path, const std::string& column, std::vector<std::string>* values,
                      InputError* error) {
  std::ifstream in(path);
  if (!in) {
    *error = {path, 0, 0, "cannot open the samples file."};
    return false;
  }
  std::string line;
  int lineno = 0, where = -1;
  std::vector<std::string> header;
  values->clear();
  while (std::getline(in, line)) {
    ++lineno;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::vector<std::string> fields = SplitRow(line, nullptr);
    if (header.empty()) {
      header = fields;
      const auto it = std::find(header.begin(), header.end(), column);
      if (it == header.end()) {
        *error = {path, lineno, 1, "no column '" + column + "'" + DidYouMean(column, header) +
                                       " to group the validation by (validation.group_by); add it, or remove the key."};
        return false;
      }
      where = static_cast<int>(it - header.begin());
      continue;
    }
    if (where >= static_cast<int>(fields.size())) {
      *error = {path, lineno, 1, "this row has no value in column '" + column + "'."};
      return false;
    }
    values->push_back(fields[where]);
  }
  return true;
}

SamplesCsvAppender::~SamplesCsvAppender() {
  if (file_) std::fclose(file_);
}

bool SamplesCsvAppender::Open(const std::string& path, const model::RigLayout& layout,
                              const std::vector<std::string>& extra, std::string* error) {
  path_ = path, layout_ = layout, extra_ = extra.size();
  std::vector<std::string> columns = SampleColumns(layout);
  if (layout.NumPoints() > 1) columns.push_back("point");
  if (layout.NumArms() > 1) columns.push_back("arm");
  columns.insert(columns.end(), extra.begin(), extra.end());
  std::string header;
  for (const std::string& c : columns) header += (header.empty() ? "" : ",") + c;
  std::ifstream existing(path);
  std::string line;
  bool fresh = true;
  while (existing && std::getline(existing, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line != header) {
      // Name what differs: the columns it lacks and those it has beyond.
      std::vector<std::string> has;
      std::stringstream fields(line);
      for (std::string f; std::getline(fields, f, ',');) has.push_back(f);
      auto missing_from = [](const std::vector<std::string>& from, const std::vector<std::string>& in) {
        std::string out;
        for (const std::string& c : from)
          if (std::find(in.begin(), in.end(), c) == in.end()) out += (out.empty() ? "" : ", ") + c;
        return out;
      };
      const std::string lacks = missing_from(columns, has), beyond = missing_from(has, columns);
      std::string what = !lacks.empty() ? "it lacks the column(s) " + lacks : "";
      if (!beyond.empty()) what += (what.empty() ? "it has the column(s) " : ", and has ") + beyond + " beyond them";
      if (what.empty()) what = "its columns are in another order";
      *error = path + ": an existing samples file that this job cannot append to (" + what +
               "): it was written by another kind of job; move it away or give another --out";
      return false;
    }
    fresh = false;
    break;
  }
  file_ = std::fopen(path.c_str(), "a");
  if (!file_) {
    *error = "cannot append to " + path + ": " + std::strerror(errno);
    return false;
  }
  if (fresh && std::fprintf(file_, "%s\n", header.c_str()) < 0) {
    *error = "cannot write " + path;
    return false;
  }
  std::fflush(file_);
  return true;
}

bool SamplesCsvAppender::Append(const model::Sample& s, const std::vector<double>& extra, std::string* error) {
  std::ostringstream row;
  row << std::setprecision(17);
  for (int k = 0; k < s.readings.size(); ++k) row << (k ? "," : "") << s.readings[k];
  row << "," << s.u_left;
  if (layout_.left.dimensions == 2) row << "," << s.v_left;
  row << "," << s.u_right;
  if (layout_.right.dimensions == 2) row << "," << s.v_right;
  row << TargetFields(layout_, s.point);
  for (size_t k = 0; k < extra_; ++k) row << "," << (k < extra.size() ? extra[k] : 0.0);
  row << "\n";
  const std::string text = row.str();
  if (!file_ || std::fwrite(text.data(), 1, text.size(), file_) != text.size() || std::fflush(file_) != 0) {
    *error = "cannot append to " + path_;
    return false;
  }
  ::fsync(::fileno(file_));
  return true;
}

bool WriteSamplesCsv(const std::string& path, const model::RigLayout& layout,
                     const std::vector<model::Sample>& samples, std::string* error,
                     const std::vector<std::pair<std::string, std::vector<double>>>& extra,
                     const std::string& comment, bool readings_only) {
  std::ostringstream out;
  out << std::setprecision(17);
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  std::vector<std::string> cols = SampleColumns(layout);
  if (readings_only) cols.resize(layout.NumReadings());
  for (size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i];
  out << TargetColumns(layout);
  // The frame time and the noise estimate when the samples have
  // them (t: all of them); a sample without a sigma among others gets the median (the σ_ref
  // its weight 1 stands for).
  bool has_t = !samples.empty();
  for (const model::Sample& s : samples) has_t = has_t && s.t == s.t;
  for (const auto& e : extra) has_t = has_t && e.first != "t";
  const double sigma_ref = model::MedianSigma(samples);
  // The move of a moving-arm sample (−1: settled), when any has one.
  bool has_move = false;
  for (const model::Sample& s : samples) has_move = has_move || s.move >= 0;
  for (const auto& e : extra) has_move = has_move && e.first != "move";
  if (has_t) out << ",t";
  if (sigma_ref > 0) out << ",sigma";
  if (has_move) out << ",move";
  for (const auto& e : extra) out << "," << e.first;
  out << "\n";
  for (size_t r = 0; r < samples.size(); ++r) {
    const model::Sample& s = samples[r];
    for (int k = 0; k < s.readings.size(); ++k) out << (k ? "," : "") << s.readings[k];
    if (!readings_only) {
      out << "," << s.u_left;
      if (layout.left.dimensions == 2) out << "," << s.v_left;
      out << "," << s.u_right;
      if (layout.right.dimensions == 2) out << "," << s.v_right;
    }
    out << TargetFields(layout, s.point);
    if (has_t) out << "," << s.t;
    if (sigma_ref > 0) out << "," << (s.sigma > 0 ? s.sigma : sigma_ref);
    if (has_move) out << "," << s.move;
    for (const auto& e : extra) out << "," << e.second[r];
    out << "\n";
  }
  return WriteFileAtomically(path, out.str(), error);
}

}  // namespace autocal::config
