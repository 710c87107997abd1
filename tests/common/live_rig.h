// The live loop's test rig: samples/default.yaml made small and quick, and a
// simulated robot in the test's process, for tests that run `autocal live`
// against it. Needs AUTOCAL_SOURCE_DIR.
#pragma once

#include <memory>
#include <regex>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "config/experiment.h"
#include "robot/sim_robot.h"
#include "tests/common/text.h"

namespace autocal::testing {

// samples/default.yaml made small and quick: seven free parameters (joint 1's
// offset, both pan offsets, both principal points), eight planned
// configurations at two head poses, a fast arm.
inline std::string SmallLiveConfig(const std::string& faults) {
  std::string c = std::regex_replace(Slurp(std::string(AUTOCAL_SOURCE_DIR) + "/samples/default.yaml"),
                                     std::regex(R"(free: \[[^\]]*\])"), "free: []");
  auto set_free = [&](const std::string& line_start, const std::string& free) {
    const size_t at = c.find(line_start);
    if (at == std::string::npos) throw std::runtime_error("test bug: no " + line_start);
    const size_t f = c.find("free: []", at);
    c.replace(f, 8, "free: [" + free + "]");
  };
  set_free("    - {convention: dh, s: -0.298", "theta_off");
  set_free("    - {convention: hayati, a: -0.25", "theta_off");
  set_free("    - {convention: dh, alpha: pi/2, limits: [-0.4, 0.2]", "theta_off");
  set_free("    left:  {dimensions: 2", "u_off, v_off");
  set_free("    right: {dimensions: 2", "u_off, v_off");
  c = c.substr(0, c.find("\nlive:"));  // the default's live and plan sections make way for these
  c += R"(
live:
  dwell: 0.4
  head_run: 4
  connect_timeout: 20
  stop: {tip_std: 0, max_configurations: 8, max_time: 300}
plan: {count: 8, head_poses: 2, min_run: 4, candidates: 2000, seed: 3}
sim_robot:
  joint_speed: 4
  joint_accel: 30
  head_speed: 3
  head_accel: 20
)" + faults;
  c = std::regex_replace(c, std::regex("validation:\n  folds: 5"), "validation:\n  folds: 0");
  // Its residuals are the fixed parameters' errors (about a pixel), not the
  // tracker's noise that the default's Huber scale is set for: least squares.
  c = std::regex_replace(c, std::regex("  loss: huber\n  loss_scale: [0-9.]+\n"), "");
  return c;
}

// Starts the simulated robot of the config at `path` (its truth, recording
// settings and sim_robot section) on ports the OS picks, into `robot`, and
// returns the arguments that point `autocal live` at it.
inline std::string StartSimRobot(const std::string& path, std::unique_ptr<robot::SimRobot>* robot) {
  config::Experiment e;
  config::InputError error;
  EXPECT_TRUE(config::LoadExperiment(path, &e, &error)) << error.Format();
  *robot = std::make_unique<robot::SimRobot>(e.simulation()->truth, e.simulation()->recording, e.sim_robot);
  std::string why;
  EXPECT_TRUE((*robot)->Start(0, &why)) << why;
  const std::string cams = "http://127.0.0.1:" + std::to_string((*robot)->camera_port());
  return " --robot tcp://127.0.0.1:" + std::to_string((*robot)->port()) + " --left " + cams + "/left.mjpg --right " +
         cams + "/right.mjpg";
}

}  // namespace autocal::testing
