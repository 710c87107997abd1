// Samples from the moving arm, at the samples level: the clock
// offset between the joint log and the cameras is found with the rig, a wrong
// fixed one biases it, weights follow each sample's sigma, and without motion
// the offset is not identifiable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "config/experiment.h"
#include "sim/motion.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "solver/incremental.h"

namespace autocal {
namespace {

struct Motion {
  model::Rig truth;                              // the default rig's truth, timed
  std::vector<Eigen::VectorXd> configurations;   // 40, the head still for runs of 20
  sim::RecordingOptions recording;
  solver::CalibrationOptions options;
};

const Motion& DefaultMotion() {
  static const Motion m = [] {
    Motion out;
    config::Experiment e;
    config::InputError error;
    EXPECT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/default.yaml", &e, &error))
        << error.Format();
    model::RigLayout layout = e.simulation()->truth.layout;
    layout.timed = true;
    out.truth = model::WithLayout(e.simulation()->truth, layout);
    std::vector<std::pair<double, double>> ranges;
    for (int i = 0; i < layout.NumReadings(); ++i) {
      const auto lim = layout.Limit(i);
      ranges.push_back(i < layout.NumJoints() ? std::make_pair(std::max(lim.first, -1.5), std::min(lim.second, 1.5))
                                              : lim);
    }
    out.configurations = sim::RandomVisibleConfigurations(out.truth, ranges, 40, 3, 20.0, 20, true);
    EXPECT_EQ(out.configurations.size(), 40u);
    out.recording = e.simulation()->recording;
    out.options = e.calibration;
    out.options.solver.loss = {};
    return out;
  }();
  return m;
}

double Mahalanobis(const solver::CalibrationResult& r, const model::Rig& truth) {
  Eigen::VectorXd e(r.free.size());
  for (size_t c = 0; c < r.free.size(); ++c) e[c] = r.rig.params[r.free[c]].value - truth.params[r.free[c]].value;
  return e.dot(r.covariance.ldlt().solve(e));
}

// A joint log 40 ms ahead of the cameras: started at 0, the offsets come out
// at 40 ms to well under 0.5 ms and the rig at the truth; held at 0 the same
// samples give a rig many std away.
TEST(TimeOffset, AJointLogFortyMillisecondsOffIsFound) {
  const Motion& m = DefaultMotion();
  sim::RecordingOptions rec = m.recording;
  rec.clock_offset = 0.040;
  sim::MotionSampleOptions o;
  o.seed = 4;
  const sim::MotionSampleSet set = sim::SimulateMotionSamples(m.truth, m.configurations, rec, o);
  ASSERT_GT(set.moving, 300);
  const model::Rig truth = model::WithTimeOffsets(m.truth, 0.040, true);

  const solver::CalibrationResult free =
      solver::Calibrate(model::WithTimeOffsets(m.truth, 0.0, true), set.samples, m.options);
  ASSERT_TRUE(free.IsSolutionUsable()) << free.message;
  for (const char* name : {"left.time_offset", "right.time_offset"}) {
    const int i = free.rig.params.Find(name);
    EXPECT_NEAR(free.rig.params[i].value, 0.040, 4 * free.std_dev[i]) << name;
    EXPECT_LT(free.std_dev[i], 0.0005) << name;
  }
  const double n = static_cast<double>(free.free.size());
  EXPECT_LT(Mahalanobis(free, truth), n + 5 * std::sqrt(2 * n));  // χ²(n) within 5σ

  const solver::CalibrationResult fixed =
      solver::Calibrate(model::WithTimeOffsets(m.truth, 0.0, false), set.samples, m.options);
  ASSERT_TRUE(fixed.IsSolutionUsable()) << fixed.message;
  EXPECT_GT(Mahalanobis(fixed, truth), 4 * Mahalanobis(free, truth));
}

// A joint-log clock that gains 100 ppm on the cameras' (8 ms over the
// recording) on top of a 20 ms offset: with the drift rates free (started
// at 0), the offsets and rates come out at the truth and the rig with them;
// with the rates held at 0 the offsets alone cannot follow the clock, and the
// same samples give a rig many std away.
TEST(TimeOffset, AClockThatDriftsIsFoundWithItsRate) {
  const Motion& m = DefaultMotion();
  sim::RecordingOptions rec = m.recording;
  rec.clock_offset = 0.020;
  rec.clock_drift = 1e-4;
  sim::MotionSampleOptions o;
  o.seed = 5;
  o.assumed_offset = rec.clock_offset;
  const sim::MotionSampleSet set = sim::SimulateMotionSamples(m.truth, m.configurations, rec, o);
  ASSERT_GT(set.moving, 300);
  double last = 0;
  for (const model::Sample& s : set.samples) last = std::max(last, s.t);
  ASSERT_GT(rec.clock_drift * last, 0.006);  // the drift's share of the clock at the end, s
  auto with_drift = [&](double offset, double drift, bool free_drift) {
    model::Rig rig = model::WithTimeOffsets(m.truth, offset, true);
    for (const char* name : {"left.time_drift", "right.time_drift"}) {
      model::Parameter& p = rig.params[rig.params.Find(name)];
      p.value = drift;
      p.free = free_drift;
    }
    return rig;
  };
  const model::Rig truth = with_drift(rec.clock_offset, rec.clock_drift, true);

  const solver::CalibrationResult free = solver::Calibrate(with_drift(0.0, 0.0, true), set.samples, m.options);
  ASSERT_TRUE(free.IsSolutionUsable()) << free.message;
  for (const char* name : {"left.time_offset", "right.time_offset"}) {
    const int i = free.rig.params.Find(name);
    EXPECT_NEAR(free.rig.params[i].value, rec.clock_offset, 4 * free.std_dev[i]) << name;
    EXPECT_LT(free.std_dev[i], 0.0005) << name;
  }
  for (const char* name : {"left.time_drift", "right.time_drift"}) {
    const int i = free.rig.params.Find(name);
    EXPECT_NEAR(free.rig.params[i].value, rec.clock_drift, 4 * free.std_dev[i]) << name;
    EXPECT_LT(free.std_dev[i], 1e-5) << name;  // 10 ppm
  }
  const double n = static_cast<double>(free.free.size());
  EXPECT_LT(Mahalanobis(free, truth), n + 5 * std::sqrt(2 * n));

  // The same samples and log on clocks that count from another epoch: both
  // from 10⁴ s (a host's since 1970), or the log alone (a robot's since its
  // boot, the offsets started there). The drift is over the log's own time
  // since its first row, so the rates and the rig come out the same, and the
  // offsets shifted by the log's epoch.
  constexpr double kEpoch = 1e4;
  std::vector<double> times = set.log->times();
  for (double& t : times) t += kEpoch;
  const auto shifted_log = std::make_shared<model::JointTrajectory>(times, set.log->rows());
  for (bool cameras_too : {true, false}) {
    std::vector<model::Sample> shifted = set.samples;
    for (model::Sample& s : shifted) s.t += cameras_too ? kEpoch : 0.0, s.log = shifted_log;
    const double log_ahead = cameras_too ? 0.0 : kEpoch;
    const solver::CalibrationResult later = solver::Calibrate(with_drift(log_ahead, 0.0, true), shifted, m.options);
    ASSERT_TRUE(later.IsSolutionUsable()) << later.message;
    for (const std::string& name : model::ClockParameterNames()) {
      const int i = free.rig.params.Find(name);
      const double expected = free.rig.params[i].value + (name.find("offset") != std::string::npos ? log_ahead : 0.0);
      EXPECT_NEAR(later.rig.params[i].value, expected, 0.01 * free.std_dev[i]) << name << ", cameras too "
                                                                                << cameras_too;
    }
    EXPECT_NEAR(later.sigma, free.sigma, 1e-6 * free.sigma);
  }

  // The rates held at 0: the rig's parameters (the clocks' left out, which
  // the two solves do not share) against the truth's, with the free solve's
  // covariance.
  const solver::CalibrationResult fixed = solver::Calibrate(with_drift(0.0, 0.0, false), set.samples, m.options);
  ASSERT_TRUE(fixed.IsSolutionUsable()) << fixed.message;
  auto rig_distance = [&](const solver::CalibrationResult& r) {
    std::vector<int> rows;
    for (size_t c = 0; c < free.free.size(); ++c)
      if (free.rig.params[free.free[c]].name.find(".time_") == std::string::npos) rows.push_back(static_cast<int>(c));
    Eigen::VectorXd e(rows.size());
    Eigen::MatrixXd cov(rows.size(), rows.size());
    for (size_t a = 0; a < rows.size(); ++a) {
      const int i = free.free[rows[a]];
      e[a] = r.rig.params[i].value - truth.params[i].value;
      for (size_t b = 0; b < rows.size(); ++b) cov(a, b) = free.covariance(rows[a], rows[b]);
    }
    return e.dot(cov.ldlt().solve(e));
  };
  std::printf("drift 100 ppm, offset 20 ms: free offsets %.4f/%.4f ms (std %.4f), drifts %.2f/%.2f ppm (std %.2f); "
              "the rig's distance to the truth %.1f free, %.1f with the drifts held at 0 (%zu parameters)\n",
              free.rig.params[free.rig.params.Find("left.time_offset")].value * 1e3,
              free.rig.params[free.rig.params.Find("right.time_offset")].value * 1e3,
              free.std_dev[free.rig.params.Find("left.time_offset")] * 1e3,
              free.rig.params[free.rig.params.Find("left.time_drift")].value * 1e6,
              free.rig.params[free.rig.params.Find("right.time_drift")].value * 1e6,
              free.std_dev[free.rig.params.Find("left.time_drift")] * 1e6, rig_distance(free), rig_distance(fixed),
              free.free.size() - 4);
  EXPECT_GT(rig_distance(fixed), 4 * rig_distance(free));
}

// Settled samples alone do not move with the clock: only the log's encoder
// noise gives the offsets' columns anything, so their std is milliseconds,
// beyond the 0.5 ms a calibration of the clocks needs, where the moving arm
// pins them to about 10 µs.
TEST(TimeOffset, IsOnlyIdentifiableWhenTheArmMoves) {
  const Motion& m = DefaultMotion();
  sim::MotionSampleOptions o;
  o.moving = false;
  const sim::MotionSampleSet set = sim::SimulateMotionSamples(m.truth, m.configurations, m.recording, o);
  ASSERT_EQ(set.moving, 0);
  const solver::CalibrationResult r =
      solver::Calibrate(model::WithTimeOffsets(m.truth, 0.0, true), set.samples, m.options);
  const int i = r.rig.params.Find("left.time_offset");
  EXPECT_TRUE(!r.IsSolutionUsable() || !(r.std_dev[i] < 0.001)) << r.message << " std " << r.std_dev[i];
  sim::MotionSampleOptions moving;
  const std::vector<model::Sample> motion_samples =
      sim::SimulateMotionSamples(m.truth, m.configurations, m.recording, moving).samples;
  const solver::CalibrationResult with_motion =
      solver::Calibrate(model::WithTimeOffsets(m.truth, 0.0, true), motion_samples, m.options);
  ASSERT_TRUE(with_motion.IsSolutionUsable()) << with_motion.message;
  EXPECT_LT(with_motion.std_dev[i], 0.05 * r.std_dev[i]);
}

// Weights are σ_ref/σ: σ̂ then estimates the noise of a typical (median)
// sample, and the weighted estimate is the more precise one (Gauss–Markov):
// every free parameter's std at most that of the unweighted estimate under
// the same noise (its sandwich covariance (JᵀJ)⁻¹JᵀΣJ(JᵀJ)⁻¹).
TEST(TimeOffset, SamplesAreWeightedByTheirSigma) {
  const Motion& m = DefaultMotion();
  sim::MotionSampleOptions o;
  o.blur_noise = 0.5;  // strongly blur-dependent noise
  o.seed = 9;
  const sim::MotionSampleSet set = sim::SimulateMotionSamples(m.truth, m.configurations, m.recording, o);
  std::vector<double> sigma;
  for (const auto& s : set.samples) sigma.push_back(s.sigma);
  std::sort(sigma.begin(), sigma.end());
  ASSERT_GT(sigma.back(), 5 * sigma.front());
  const double ref = sigma[sigma.size() / 2];
  const model::Rig truth = model::WithTimeOffsets(m.truth, m.recording.clock_offset, true);
  const solver::CalibrationResult weighted = solver::Calibrate(truth, set.samples, m.options);
  ASSERT_TRUE(weighted.IsSolutionUsable()) << weighted.message;
  EXPECT_NEAR(weighted.sigma, ref, 0.1 * ref);

  const model::LoopModel loop(truth.layout);
  auto jacobian = [&](const std::vector<model::Sample>& samples) {
    solver::CalibrationProblem problem(loop, truth.params, samples, model::ResidualKind::kImage);
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    EXPECT_TRUE(solver::StackResiduals(problem, problem.FreeValues(), &r, &J));
    return J;
  };
  std::vector<model::Sample> flat = set.samples;
  for (auto& s : flat) s.weight = 1;
  const Eigen::MatrixXd Jw = jacobian(set.samples), J = jacobian(flat);
  const int k = loop.ResidualSize(model::ResidualKind::kImage);
  Eigen::VectorXd var(J.rows());
  for (int row = 0; row < J.rows(); ++row) var[row] = set.samples[row / k].sigma * set.samples[row / k].sigma;
  const Eigen::MatrixXd cov_w = (Jw.transpose() * Jw).inverse() * ref * ref;
  const Eigen::MatrixXd A = (J.transpose() * J).inverse();
  const Eigen::MatrixXd cov_u = A * (J.transpose() * var.asDiagonal() * J) * A;
  std::vector<double> ratio;
  for (int c = 0; c < J.cols(); ++c) ratio.push_back(std::sqrt(cov_w(c, c) / cov_u(c, c)));
  std::sort(ratio.begin(), ratio.end());
  EXPECT_LE(ratio.back(), 1.0 + 1e-6);
  EXPECT_LT(ratio[ratio.size() / 2], 0.9);
}

// The frames of one move share part of their error (the tracker's, from the
// tip's shading or the background behind a streak): counted as independent,
// 1500 samples would claim stds several times too small. The covariance is
// widened by the delete-one-cluster jackknife: over 16 draws the errors over
// the reported stds have an RMS a little under 1 (0.87; the plain
// cluster-robust sandwich, which a few times as many clusters as parameters
// pulls small, gave 1.18), where σ̂²A⁻¹ (the same samples with their moves
// forgotten) gives well over 1.5. Without a shared error it stays near
// σ̂²A⁻¹, and the squared Mahalanobis distance to the truth stays χ²-like:
// widened 1.13 with a cluster per move, 1.30 (RMS 0.75) since 2026-12-20,
// a cluster being a settled sample with the halves of the moves at it (60
// clusters of about 40 samples, where the jackknife leans larger; with
// shared errors RMS 0.91, widened 4.11).
TEST(TimeOffset, TheFramesOfOneMoveShareTheirErrorAndTheStdsSaySo) {
  const Motion& m = DefaultMotion();
  const model::Rig truth = model::WithTimeOffsets(m.truth, m.recording.clock_offset, true);
  // And with the cameras alone free (79 clusters against 14 parameters).
  model::Rig cameras = truth;
  for (int i = 0; i < cameras.params.size(); ++i)
    cameras.params[i].free = cameras.params[i].free && (cameras.params[i].name.rfind("left.", 0) == 0 ||
                                                        cameras.params[i].name.rfind("right.", 0) == 0);
  std::vector<double> mahalanobis;  // of the last call's draws
  auto rms_z = [&](double move_noise, bool forget_moves, double* widening, const model::Rig& start) {
    double sum = 0;
    int count = 0;
    *widening = 0;
    mahalanobis.clear();
    for (int draw = 0; draw < 16; ++draw) {
      sim::MotionSampleOptions o;
      o.seed = 100 + draw;
      o.move_noise = move_noise;
      std::vector<model::Sample> samples = sim::SimulateMotionSamples(m.truth, m.configurations, m.recording, o).samples;
      if (forget_moves)
        for (model::Sample& s : samples) s.move = -1;
      const solver::CalibrationResult r = solver::Calibrate(start, samples, m.options);
      EXPECT_TRUE(r.IsSolutionUsable()) << r.message;
      if (!r.IsSolutionUsable()) continue;
      EXPECT_EQ(r.moves > 0, !forget_moves);
      *widening += r.move_widening / 16;
      mahalanobis.push_back(Mahalanobis(r, start));
      for (int i : r.free) {
        const double z = (r.rig.params[i].value - truth.params[i].value) / r.std_dev[i];
        sum += z * z, ++count;
      }
    }
    return std::sqrt(sum / std::max(count, 1));
  };
  double shared_widening, forgotten_widening, independent_widening, cameras_widening;
  const double shared = rms_z(0.1, false, &shared_widening, truth);
  const double forgotten = rms_z(0.1, true, &forgotten_widening, truth);
  const double independent = rms_z(0.0, false, &independent_widening, truth);
  std::sort(mahalanobis.begin(), mahalanobis.end());
  const double n = static_cast<double>(truth.params.NumFree()), median_mahalanobis = mahalanobis[8];
  EXPECT_LT(median_mahalanobis, n + 3 * std::sqrt(2 * n)) << "χ²(" << n << ")";
  const double camera_only = rms_z(0.1, false, &cameras_widening, cameras);
  std::printf("RMS of error/std over 16 draws: %.2f with the moves (std widened %.2fx), %.2f without; "
              "no shared error: %.2f (widened %.2fx)\n",
              shared, shared_widening, forgotten, independent, independent_widening);
  std::printf("no shared error: squared Mahalanobis distance to the truth %.0f (median) for %.0f parameters\n",
              median_mahalanobis, n);
  std::printf("the cameras alone free: %.2f (std widened %.2fx)\n", camera_only,
              cameras_widening);
  EXPECT_GT(camera_only, 0.75);
  EXPECT_LT(camera_only, 1.3);
  EXPECT_GT(cameras_widening, 2.0);
  EXPECT_GT(shared, 0.7);
  EXPECT_LT(shared, 1.1);
  EXPECT_GT(forgotten, 1.5);
  EXPECT_GT(shared_widening, 2.0);
  EXPECT_GT(independent, 0.7);
  EXPECT_LT(independent, 1.25);
  EXPECT_GE(independent_widening, 1.0);
  EXPECT_LT(independent_widening, 1.4);
}

// The live loop's running solution (solver/incremental) adds each new sample
// to the normal equations of the last full calibration: its std keep that
// calibration's widening for the moves, so they stay near those a full
// calibration of all the samples reports, where σ̂²(JᵀJ)⁻¹ alone would claim
// them several times smaller.
TEST(TimeOffset, TheRunningSolutionKeepsTheWideningForTheMoves) {
  const Motion& m = DefaultMotion();
  const model::Rig truth = model::WithTimeOffsets(m.truth, m.recording.clock_offset, true);
  sim::MotionSampleOptions o;
  o.seed = 7;
  o.move_noise = 0.1;
  const std::vector<model::Sample> all =
      sim::SimulateMotionSamples(m.truth, m.configurations, m.recording, o).samples;
  const std::vector<model::Sample> first(all.begin(), all.begin() + all.size() * 2 / 3);
  const solver::CalibrationResult base = solver::Calibrate(truth, first, m.options);
  ASSERT_TRUE(base.IsSolutionUsable()) << base.message;
  EXPECT_GT(base.move_widening, 2.0);
  solver::IncrementalCalibration running(base);
  for (size_t i = first.size(); i < all.size(); ++i) running.Add(all[i]);
  const solver::CalibrationResult full = solver::Calibrate(truth, all, m.options);
  ASSERT_TRUE(full.IsSolutionUsable()) << full.message;
  std::vector<double> ratio;
  for (size_t c = 0; c < full.free.size(); ++c)
    ratio.push_back(std::sqrt(running.Covariance()(c, c) / full.covariance(c, c)));
  std::sort(ratio.begin(), ratio.end());
  const double median = ratio[ratio.size() / 2];
  std::printf("running over full calibration's std: median %.2f (%.2f–%.2f); widening %.2fx then %.2fx\n", median,
              ratio.front(), ratio.back(), base.move_widening, full.move_widening);
  EXPECT_GT(median, 0.75);
  EXPECT_LT(median, 1.33);
  // And its estimate is the full calibration's (the problem is near linear
  // here, though the estimate moved several of the first samples' std).
  const model::Rig estimate = running.Estimate();
  double worst = 0;
  for (size_t c = 0; c < full.free.size(); ++c) {
    const int i = full.free[c];
    worst = std::max(worst, std::abs(estimate.params[i].value - full.rig.params[i].value) / full.std_dev[i]);
  }
  std::printf("running estimate off the full calibration's by %.2f std at most\n", worst);
  EXPECT_LT(worst, 0.5);
}

}  // namespace
}  // namespace autocal
