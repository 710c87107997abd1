// autocal_bench_motion's grading of rendered runs (motion_rendered.cc): each
// returns the process's exit status and prints its tables.
#pragma once

#include <string>

namespace autocal::bench {

// A run's settled tips against the ball centre's projection and its
// outline's centre (RUN_DIR/recording/truth_samples.csv as the truth).
int Outline(const char* config_path, const std::string& run_dir, const std::string& samples_path);

// A run's moving-arm samples against the ball's true image over each
// exposure; `per_sample`, when not empty, a CSV of each sample's error.
int Moves(const char* config_path, const std::string& run_dir, const std::string& samples_path,
          const std::string& per_sample);

}  // namespace autocal::bench
