// A start found from the data (app/initialize.h): from cameras 0.5 m and 30°
// away and focal lengths 20 % off, the fixed-camera UR5-like rig and the PUMA
// on its verging head converge to the same minimum as from the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "app/initialize.h"
#include "config/experiment.h"
#include "model/camera_pose.h"
#include "sim/samples.h"
#include "solver/calibration.h"

namespace autocal::app {
namespace {

config::Experiment Load(const std::string& name) {
  config::Experiment e;
  config::InputError error;
  EXPECT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/" + name, &e, &error))
      << error.Format();
  return e;
}

// The angle (rad) and distance between two poses.
std::pair<double, double> PoseGap(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return {Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle(), (a.translation() - b.translation()).norm()};
}

// The truth with each camera moved by 0.5 m and turned by 30° and every focal
// length 20 % long: `far_rig` sets the poses, in whatever parameters the rig has.
void ExpectSameMinimumFromFarOff(const config::Experiment& e, const model::Rig& far) {
  const model::Rig& truth = e.simulation()->truth;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(truth.layout.NumReadings());
  for (const std::string cam : {"left", "right"}) {
    const auto [angle, distance] = PoseGap(model::CameraPose(far, cam, zero), model::CameraPose(truth, cam, zero));
    EXPECT_GT(angle, 0.45) << cam;  // at least 26°
    EXPECT_GT(distance, 0.4) << cam;
  }
  const auto samples = sim::VisibleSamples(
      sim::SimulateSamples(truth, e.simulation()->configurations, e.simulation()->noise));
  solver::CalibrationOptions options = e.calibration;

  model::Rig from_truth = e.rig;
  from_truth.params.SetValues(truth.params.Values());
  const solver::CalibrationResult reference = solver::Calibrate(from_truth, samples, options);
  ASSERT_TRUE(reference.IsSolutionUsable()) << reference.message;

  const Start start = FindStart(far, samples, solver::CalibrationOptions::Initialize::kAutoFocal);
  EXPECT_TRUE(start.initialized) << start.note;
  EXPECT_TRUE(start.NominalFarFromData());
  EXPECT_LT(start.rms_start, 0.1 * start.rms_nominal) << start.note;
  const solver::CalibrationResult r = solver::Calibrate(start.rig, samples, options);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  EXPECT_NEAR(r.final_cost, reference.final_cost, 1e-6 * reference.final_cost);
  // The same minimum: every value within 1e-3 std, an angle a whole turn
  // away being the same angle.
  for (int i : r.free) {
    double d = r.rig.params[i].value - reference.rig.params[i].value;
    const std::string& name = r.rig.params[i].name;
    const std::string p = name.substr(name.rfind('.') + 1);
    if (p == "theta_off" || p == "alpha" || p == "beta") d = std::remainder(d, 2 * M_PI);
    EXPECT_LT(std::abs(d), 1e-3 * reference.std_dev[i]) << name;
  }
}

// The OpenCV-to-paper flip got wrong (a camera turned by π about its x axis,
// docs/ARCHITECTURE.md §3): every tip is behind it, and LM cannot even start. The start
// from the data does not depend on the nominal pose and gets there.
TEST(InitializeFromData, ACameraWithTheOpenCvFlipWrongIsFoundAgain) {
  const config::Experiment e = Load("fixed_cameras.yaml");
  const model::Rig& truth = e.simulation()->truth;
  const auto samples = sim::VisibleSamples(
      sim::SimulateSamples(truth, e.simulation()->configurations, e.simulation()->noise));
  model::Rig flipped = e.rig;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(flipped.layout.NumReadings());
  Eigen::Isometry3d pose = model::CameraPose(flipped, "left", zero);
  pose = pose * model::CvFromAutocal();
  model::SetCameraPose(pose, "left", &flipped);
  const solver::CalibrationResult plain = solver::Calibrate(flipped, samples, e.calibration);
  EXPECT_FALSE(plain.IsSolutionUsable()) << plain.message;
  const Start start = FindStart(flipped, samples, e.calibration.initialize);
  EXPECT_EQ(start.unprojected_nominal, static_cast<int>(samples.size()));
  EXPECT_EQ(start.unprojected_start, 0) << start.note;
  const solver::CalibrationResult r = solver::Calibrate(start.rig, samples, e.calibration);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  const solver::CalibrationResult reference = solver::Calibrate(e.rig, samples, e.calibration);
  EXPECT_NEAR(r.final_cost, reference.final_cost, 1e-6 * reference.final_cost);
}

TEST(InitializeFromData, FixedCamerasFarOffConvergeToTheSameMinimum) {
  const config::Experiment e = Load("fixed_cameras.yaml");
  model::Rig far = e.simulation()->truth;
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n(0, 1);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(far.layout.NumReadings());
  for (const std::string cam : {"left", "right"}) {
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const Eigen::Vector3d shift = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized() * 0.5;
    Eigen::Isometry3d pose = model::CameraPose(far, cam, zero);
    pose.linear() = pose.linear() * Eigen::AngleAxisd(M_PI / 6, axis).toRotationMatrix();
    pose.translation() += shift;
    model::SetCameraPose(pose, cam, &far);
    far.params[far.params.Find(cam + ".f")].value *= 1.2;
  }
  for (int i = 0; i < far.params.size(); ++i) far.params[i].free = e.rig.params[i].free;
  ExpectSameMinimumFromFarOff(e, far);
}

TEST(InitializeFromData, PumaOnItsVergingHeadFarOffConvergesToTheSameMinimum) {
  const config::Experiment e = Load("stereo_arm6.yaml");
  model::Rig far = e.simulation()->truth;
  auto add = [&](const std::string& name, double d) { far.params[far.params.Find(name)].value += d; };
  add("head.2.theta_off", M_PI / 6);  // the left camera panned by 30° …
  add("head.2.s", 0.5);              // … on an axis 0.5 m higher
  add("head.1.theta_off", -M_PI / 6);  // the right one panned the other way …
  add("head.1.a", -0.5);               // … with the baseline 0.5 m longer
  for (const char* cam : {"left", "right"}) far.params[far.params.Find(std::string(cam) + ".f")].value *= 1.2;
  for (int i = 0; i < far.params.size(); ++i) far.params[i].free = e.rig.params[i].free;
  ExpectSameMinimumFromFarOff(e, far);
}

}  // namespace
}  // namespace autocal::app
