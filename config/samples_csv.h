// The samples CSV of docs/FORMATS.md: one header row, comma separated, '#' starts a
// comment line, columns by name in any order: t (optional), joint_1 … joint_N,
// cam_right, cam_left, u_left, v_left, u_right, v_right (v_* absent for
// one-dimensional cameras). Besides these only the documented extra columns
// (ExtraSampleColumns) may appear: any other is an error naming it, so that a
// misnamed or foreign column (a joint_7 against a six-joint rig) is never
// silently ignored. docs/FORMATS.md lists them.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "config/error.h"
#include "model/loop.h"
#include "model/rig.h"

namespace autocal::config {

// Column names a layout needs, in the order autocal writes them.
std::vector<std::string> SampleColumns(const model::RigLayout& layout);
// The names a `point` column takes: "tip" (point 0), then rig.points' names.
// Files of a rig with several points get the column after the image columns.
std::vector<std::string> PointNames(const model::RigLayout& layout);
// What the point column says of a target (model::Sample::point): a point's
// name, or "tip" for any arm's tip. With several arms (rig.arms) an `arm`
// column names the row's arm: the tip is that arm's, a point must be on it;
// without the column a point's row is of the point's arm, a tip's of the
// first arm.
const std::string& PointLabel(const model::RigLayout& layout, int target);

// The extra columns a samples file may hold, read past: what the tracker
// writes (t, configuration, detections, spread_left, spread_right,
// quality_left, quality_right), what simulate adds to truth_samples.csv
// (t_begin, t_end, visible_left, visible_right), identifiers a user keeps
// (pose, recording, group), and any column whose name starts with "x_" (the
// user's own).
const std::vector<std::string>& ExtraSampleColumns();
bool IsExtraSampleColumn(const std::string& name);

// With `readings_only`, the image columns are not required (and not read):
// for `predict`, which needs only the angles.
bool ReadSamplesCsv(const std::string& path, const model::RigLayout& layout,
                    std::vector<model::Sample>* samples, InputError* error,
                    bool readings_only = false);

// Writes the samples atomically. `extra` columns (name, one value per sample)
// follow the standard ones; `comment` lines go above the header as '#' lines.
// With `readings_only`, the image columns are left out (configurations, not
// measurements: a plan).
bool WriteSamplesCsv(const std::string& path, const model::RigLayout& layout,
                     const std::vector<model::Sample>& samples, std::string* error,
                     const std::vector<std::pair<std::string, std::vector<double>>>& extra = {},
                     const std::string& comment = "", bool readings_only = false);

// Appends samples to a samples CSV as they come, each row written and
// flushed at once (the live loop: nothing recorded is lost on a crash or a
// Ctrl-C). A new file gets the header; an existing one must have the same
// columns, and its rows stay (a restart resumes from them).
class SamplesCsvAppender {
 public:
  bool Open(const std::string& path, const model::RigLayout& layout, const std::vector<std::string>& extra,
            std::string* error);
  bool Append(const model::Sample& sample, const std::vector<double>& extra, std::string* error);

 private:
  std::string path_;
  model::RigLayout layout_;
  size_t extra_ = 0;
  std::FILE* file_ = nullptr;

 public:
  ~SamplesCsvAppender();
};

// One column of a samples CSV as text, one value per data row, in the order
// ReadSamplesCsv reads the rows (validation.group_by's labels). False with
// `error` when the file has no such column.
bool ReadSampleColumn(const std::string& path, const std::string& column, std::vector<std::string>* values,
                      InputError* error);

}  // namespace autocal::config
