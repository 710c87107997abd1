// libFuzzer target: the recording's tables (tracker/table.h): the joint log
// (the settled configurations `check` takes from it, and the trajectory timed
// samples are interpolated on) and a frame-timestamp file. Whatever reads has
// strictly increasing, finite times.
#include <cmath>

#include "tests/fuzz/fuzz_input.h"
#include "tracker/table.h"
#include "model/trajectory.h"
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
  tracker::RecordingFiles files;
  files.joint_log = path;
  std::vector<Eigen::VectorXd> configurations;
  if (tracker::SettledConfigurations(files, layout, tracker::Options(), &configurations, &error))
    for (const Eigen::VectorXd& q : configurations) AUTOCAL_FUZZ_ASSERT(q.size() == 4 && q.allFinite(), "settled");
  // The log timed samples take their readings from: interpolated anywhere in
  // its span, and its ends, it gives finite readings (and rates) of its size.
  model::JointTrajectory trajectory;
  if (tracker::ReadJointLog(files, layout, &trajectory, &error)) {
    AUTOCAL_FUZZ_ASSERT(trajectory.size() >= 2 && trajectory.NumReadings() == 4, "joint log rows");
    Eigen::VectorXd q, qdot;
    for (double f : {0.0, 0.25, 0.5, 0.999, 1.0}) {
      const double t = trajectory.begin() + f * (trajectory.end() - trajectory.begin());
      trajectory.At(t, &q, &qdot);
      AUTOCAL_FUZZ_ASSERT(q.size() == 4 && q.allFinite() && qdot.allFinite(), "interpolated at " + std::to_string(t));
    }
  } else {
    AUTOCAL_FUZZ_ASSERT(error.rfind(path, 0) == 0, error);
  }
  return 0;
}
