// The tracker on a simulated recording generated here, graded against the
// recording's truth (truth_samples.csv): every configuration whose tip both
// cameras see gives a sample, none whose tip is hidden does, and the image
// coordinates are within the accuracy the tracker issue asks for.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/experiment.h"
#include "sim/recording.h"
#include "tracker/tracker.h"

namespace autocal::tracker {
namespace {

namespace fs = std::filesystem;

TEST(TrackerDefaultRecording, FindsEveryVisibleTipAndNoHiddenOne) {
  // samples/default.yaml, shortened to 12 configurations (two head poses).
  std::ifstream in(std::string(AUTOCAL_SOURCE_DIR) + "/samples/default.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  yaml.replace(yaml.find("      count: 30"), 15, "      count: 12");
  const fs::path dir = fs::temp_directory_path() / ("autocal_track_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "config.yaml") << yaml;
  config::Experiment e;
  config::InputError error;
  ASSERT_TRUE(config::LoadExperiment((dir / "config.yaml").string(), &e, &error)) << error.Format();
  sim::RecordingSummary summary;
  std::string err;
  ASSERT_TRUE(sim::WriteRecording(e.simulate->truth, e.simulate->configurations, e.simulate->recording,
                                  dir.string(), &summary, &err)) << err;

  RecordingFiles files{(dir / "left.avi").string(), (dir / "right.avi").string(),
                       (dir / "left_frames.csv").string(), (dir / "right_frames.csv").string(),
                       (dir / "joints.csv").string()};
  std::vector<TrackedSample> samples;
  Stats stats;
  ASSERT_TRUE(Track(files, e.rig.layout, Options(), &samples, &stats, &err)) << err;
  EXPECT_EQ(stats.settled, 12);

  int visible = 0;
  for (const auto& s : summary.settled) visible += s.visible_left && s.visible_right;
  ASSERT_GE(visible, 6);
  std::vector<double> errors;
  int found = 0;
  for (const sim::SettledConfiguration& truth : summary.settled) {
    const TrackedSample* match = nullptr;
    for (const auto& s : samples)
      if (s.t >= truth.t_begin - 0.05 && s.t <= truth.t_end + 0.05) match = &s;
    const bool both = truth.visible_left && truth.visible_right;
    if (!both) {
      EXPECT_EQ(match, nullptr) << "a sample from configuration " << truth.index << ", whose tip is hidden";
      continue;
    }
    if (!match) continue;
    ++found;
    errors.push_back(std::hypot(match->sample.u_left - truth.uv_left[0], match->sample.v_left - truth.uv_left[1]));
    errors.push_back(std::hypot(match->sample.u_right - truth.uv_right[0], match->sample.v_right - truth.uv_right[1]));
  }
  EXPECT_EQ(found, visible);  // ≥ 99 % of the visible ones: all of these
  ASSERT_FALSE(errors.empty());
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2], worst = errors.back();
  std::printf("tracker: %d of %d visible configurations, tip error median %.3f px, max %.3f px\n", found, visible,
              median, worst);
  EXPECT_LE(median, 0.1);
  EXPECT_LE(worst, 0.5);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace autocal::tracker
