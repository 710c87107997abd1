// The samples CSV of DESIGN.md §5: one header row, comma separated, '#' starts a
// comment line, columns by name in any order: t (optional), joint_1 … joint_N,
// cam_right, cam_left, u_left, v_left, u_right, v_right (v_* absent for
// one-dimensional cameras). Unknown extra columns are kept in the file and
// ignored here.
#pragma once

#include <string>
#include <vector>

#include "config/error.h"
#include "model/loop.h"
#include "model/rig.h"

namespace autocal::config {

// Column names a layout needs, in the order autocal writes them.
std::vector<std::string> SampleColumns(const model::RigLayout& layout);

// With `readings_only`, the image columns are not required (and not read):
// for `predict`, which needs only the angles.
bool ReadSamplesCsv(const std::string& path, const model::RigLayout& layout,
                    std::vector<model::Sample>* samples, InputError* error,
                    bool readings_only = false);

// Writes the samples atomically. `extra` columns (name, one value per sample)
// follow the standard ones; `comment` lines go above the header as '#' lines.
bool WriteSamplesCsv(const std::string& path, const model::RigLayout& layout,
                     const std::vector<model::Sample>& samples, std::string* error,
                     const std::vector<std::pair<std::string, std::vector<double>>>& extra = {},
                     const std::string& comment = "");

}  // namespace autocal::config
