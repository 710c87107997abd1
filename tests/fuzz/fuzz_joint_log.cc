// libFuzzer target: the recording's tables (tracker/table.h): the joint log
// (and the settled configurations `check` takes from it) and a frame-timestamp
// file. Whatever reads has strictly increasing, finite times.
#include <cmath>

#include "tests/fuzz/fuzz_input.h"
#include "tracker/table.h"
#include "tracker/tracker.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace autocal;
  const std::string path = fuzz::AsFile(data, size, "table.csv");
  auto increasing = [](const tracker::Table& t) {
    for (size_t i = 0; i < t.rows.size(); ++i) {
      for (double v : t.rows[i])
        if (!std::isfinite(v)) return false;
      if (i > 0 && !(t.rows[i][0] > t.rows[i - 1][0])) return false;
    }
    return !t.rows.empty();
  };
  tracker::Table log, frames;
  std::string error;
  if (tracker::ReadTable(path, {"t", "joint_1", "joint_2", "cam_right", "cam_left"}, &log, &error))
    AUTOCAL_FUZZ_ASSERT(increasing(log), "joint log");
  else
    AUTOCAL_FUZZ_ASSERT(error.rfind(path, 0) == 0, error);
  if (tracker::ReadFrameTimestamps(path, &frames, &error)) AUTOCAL_FUZZ_ASSERT(increasing(frames), "timestamps");
  model::RigLayout layout;
  layout.arm.assign(3, model::Convention::kDH);
  std::vector<Eigen::VectorXd> configurations;
  if (tracker::SettledConfigurations(path, layout, tracker::Options(), &configurations, &error))
    for (const Eigen::VectorXd& q : configurations) AUTOCAL_FUZZ_ASSERT(q.size() == 4 && q.allFinite(), "settled");
  return 0;
}
