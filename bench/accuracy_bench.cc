// Monte-Carlo accuracy of the calibration on samples/stereo_arm6.yaml (or
// another simulated config, such as samples/fisheye_head.yaml) against the
// Cramér–Rao bound.
//
// For each of N noise draws (same configurations, new pixel noise) the rig is
// calibrated from its nominal values. Per free parameter it prints
//   emp/pred  empirical std of the estimates over the mean reported std,
//   rms/crb   RMS error against the truth over the CRB std, where the bound is
//             σ²(JᵀJ)⁻¹ with J the image-space Jacobian at the truth;
//   bias/std  the mean error over the empirical std;
// then the held-out prediction error (fresh configurations, noise-free): image
// RMS in px and tip position error in mm. The paper's task-space estimator
// cannot model distortion, so it is compared with the image-space one on the
// same draws of the rig with distortion set to zero.
//
// Usage: autocal_bench_accuracy [DRAWS=500] [CONFIG=samples/stereo_arm6.yaml]
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "bench/experiment.h"
#include "config/experiment.h"
#include "model/loop.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "solver/problem.h"

namespace {

using namespace autocal;

struct Draws {
  std::vector<Eigen::VectorXd> estimates, stds;  // free parameters per converged draw
  std::vector<double> heldout_px, heldout_mm, heldout_cam_mm;  // tip in base / in the left camera
  int failed = 0;
};

Eigen::VectorXd FreeOf(const model::Rig& rig, const std::vector<int>& free) {
  Eigen::VectorXd x(free.size());
  for (size_t c = 0; c < free.size(); ++c) x[c] = rig.params[free[c]].value;
  return x;
}


Draws Run(const model::Rig& nominal, const model::Rig& truth,
          const std::vector<Eigen::VectorXd>& configs, const std::vector<Eigen::VectorXd>& heldout,
          double sigma, int draws, model::ResidualKind kind) {
  Draws out;
  std::mutex mu;
  std::atomic<int> next{0};
  const std::vector<int> free = nominal.params.FreeIndices();
  const model::LoopModel loop(truth.layout);
  const Eigen::VectorXd tv = truth.params.Values();
  auto worker = [&]() {
    for (int d; (d = next++) < draws;) {
      const auto samples = sim::VisibleSamples(
          sim::SimulateSamples(truth, configs, {sigma, static_cast<std::uint64_t>(1000 + d)}));
      solver::CalibrationOptions o;
      o.residual = kind;
      o.solver.num_threads = 1;
      const solver::CalibrationResult r = solver::Calibrate(nominal, samples, o);
      if (!r.IsSolutionUsable()) {
        std::lock_guard<std::mutex> lock(mu);
        ++out.failed;
        continue;
      }
      const Eigen::VectorXd ev = r.rig.params.Values();
      double px2 = 0, mm2 = 0, cam2 = 0;
      int n_px = 0;
      for (const auto& q : heldout) {
        const model::Prediction a = loop.Predict(ev.data(), q), b = loop.Predict(tv.data(), q);
        px2 += (a.uv_left - b.uv_left).squaredNorm() + (a.uv_right - b.uv_right).squaredNorm();
        n_px += 4;
        mm2 += (a.tip_in_base - b.tip_in_base).squaredNorm();
        cam2 += (a.tip_in_left - b.tip_in_left).squaredNorm();
      }
      Eigen::VectorXd sd(free.size());
      for (size_t c = 0; c < free.size(); ++c) sd[c] = r.std_dev[free[c]];
      std::lock_guard<std::mutex> lock(mu);
      out.estimates.push_back(FreeOf(r.rig, free));
      out.stds.push_back(sd);
      out.heldout_px.push_back(std::sqrt(px2 / n_px));
      out.heldout_mm.push_back(1000.0 * std::sqrt(mm2 / heldout.size()));
      out.heldout_cam_mm.push_back(1000.0 * std::sqrt(cam2 / heldout.size()));
    }
  };
  std::thread a(worker), b(worker);
  a.join();
  b.join();
  return out;
}

struct Stats {
  Eigen::VectorXd emp_over_pred, rms_over_crb, bias_over_std;  // the last: mean error over the empirical std
};

Stats Summarise(const Draws& d, const Eigen::VectorXd& truth, const Eigen::VectorXd& crb) {
  const int n = static_cast<int>(truth.size()), k = static_cast<int>(d.estimates.size());
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(n), mean_sd = Eigen::VectorXd::Zero(n),
                  var = Eigen::VectorXd::Zero(n), mse = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < k; ++i) {
    mean += d.estimates[i] / k;
    mean_sd += d.stds[i] / k;
  }
  for (int i = 0; i < k; ++i) {
    var += (d.estimates[i] - mean).cwiseAbs2() / (k - 1);
    mse += (d.estimates[i] - truth).cwiseAbs2() / k;
  }
  return {var.cwiseSqrt().cwiseQuotient(mean_sd), mse.cwiseSqrt().cwiseQuotient(crb),
          (mean - truth).cwiseQuotient(var.cwiseSqrt())};
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

}  // namespace

int main(int argc, char** argv) {
  const int draws = argc > 1 ? std::atoi(argv[1]) : 500;
  config::Experiment e;
  if (!bench::LoadSimulatedExperiment(argc, argv, 2, "stereo_arm6.yaml", &e)) return 2;
  const model::Rig& truth = e.simulation()->truth;
  const double sigma = e.simulation()->noise.sigma;
  const auto& configs = e.simulation()->configurations;
  const auto heldout = sim::RandomVisibleConfigurations(truth, sim::ReadingRanges(configs), 200, 777, 20.0);
  const std::vector<int> free = e.rig.params.FreeIndices();
  const Eigen::VectorXd truth_x = FreeOf(truth, free);

  std::printf("autocal accuracy: %s, %zu configurations, σ = %g px, %d draws, %zu held-out configurations\n",
              e.name.c_str(), configs.size(), sigma, draws, heldout.size());
  const Eigen::VectorXd crb = bench::CramerRaoStd(truth, configs, sigma);
  const Draws image = Run(e.rig, truth, configs, heldout, sigma, draws, model::ResidualKind::kImage);
  const Stats s = Summarise(image, truth_x, crb);
  std::printf("\nimage-space estimator (with distortion): %zu converged, %d failed\n", image.estimates.size(),
              image.failed);
  std::printf("%-20s %12s %12s %10s %10s %10s\n", "parameter", "truth", "CRB std", "emp/pred", "rms/crb", "bias/std");
  for (size_t c = 0; c < free.size(); ++c)
    std::printf("%-20s %12.6g %12.4g %10.3f %10.3f %+10.3f\n", e.rig.params[free[c]].name.c_str(), truth_x[c], crb[c],
                s.emp_over_pred[c], s.rms_over_crb[c], s.bias_over_std[c]);
  std::printf("emp/pred: min %.3f, max %.3f, mean %.3f; rms/crb: min %.3f, max %.3f, mean %.3f; |bias|/std: max %.3f\n",
              s.emp_over_pred.minCoeff(), s.emp_over_pred.maxCoeff(), s.emp_over_pred.mean(),
              s.rms_over_crb.minCoeff(), s.rms_over_crb.maxCoeff(), s.rms_over_crb.mean(),
              s.bias_over_std.cwiseAbs().maxCoeff());
  std::printf("held-out prediction error (mean over draws): image %.4f px RMS; tip %.3f mm RMS in base "
              "coordinates, %.3f mm RMS in the left camera frame\n",
              Mean(image.heldout_px), Mean(image.heldout_mm), Mean(image.heldout_cam_mm));

  // Image vs the paper's task-space estimator on the same draws, without distortion.
  model::Rig nominal0 = e.rig, truth0 = truth;
  // (A pinhole's: the other models' lenses without coefficients are still theirs.)
  if (e.rig.layout.left.model != model::CameraModel::kPinholeOpenCv ||
      e.rig.layout.right.model != model::CameraModel::kPinholeOpenCv)
    return 0;
  for (model::Rig* rig : {&nominal0, &truth0})
    for (const char* cam : {"left", "right"})
      for (const std::string& name : model::LensParameterNames(rig->layout, cam)) {
        model::Parameter& p = rig->params[rig->params.Find(name)];
        p.value = 0.0;
        p.free = false;
      }
  const std::vector<int> free0 = nominal0.params.FreeIndices();
  const Eigen::VectorXd truth0_x = FreeOf(truth0, free0);
  const Eigen::VectorXd crb0 = bench::CramerRaoStd(truth0, configs, sigma);
  std::printf("\nthe same rig without distortion, same draws: image-space vs the paper's task-space (eq. 13)\n");
  std::printf("%-10s %10s %8s %14s %14s %14s %12s %14s %14s\n", "estimator", "converged", "failed",
              "rms/crb mean", "rms/crb max", "emp/pred mean", "held-out px", "tip mm (base)", "tip mm (cam)");
  for (model::ResidualKind kind : {model::ResidualKind::kImage, model::ResidualKind::kTask}) {
    const Draws d = Run(nominal0, truth0, configs, heldout, sigma, draws, kind);
    if (d.estimates.size() < 2) {
      std::printf("%-10s %10zu %8d\n", model::ResidualKindNames()(kind), d.estimates.size(), d.failed);
      continue;
    }
    const Stats st = Summarise(d, truth0_x, crb0);
    std::printf("%-10s %10zu %8d %14.3f %14.3f %14.3f %12.4f %14.3f %14.3f\n", model::ResidualKindNames()(kind),
                d.estimates.size(), d.failed, st.rms_over_crb.mean(), st.rms_over_crb.maxCoeff(),
                st.emp_over_pred.mean(), Mean(d.heldout_px), Mean(d.heldout_mm), Mean(d.heldout_cam_mm));
  }
  return 0;
}
