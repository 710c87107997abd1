// Planned against random configurations, and
// target-free calibration against a checkerboard.
//
// For the default rig and stereo_arm6 (a PUMA 560 within its published
// limits in front of a verging head) and N = 30, 60, 100, 200 configurations,
// chosen by the planner on the NOMINAL rig or at random from the same
// candidates (same limits, same visibility test), everything is evaluated on
// the TRUE rig at σ = 0.05 px per image coordinate:
//   seen      configurations the true rig sees (in front, in both images);
//   std       the Cramér–Rao std of every free parameter (σ²(JᵀJ)⁻¹ at the truth),
//             printed after each table as planned over random per parameter;
//   board     the worst ratio of the left camera's intrinsic std (f, aspect,
//             u_off, v_off, k1, k2) to a 9×6 checkerboard's in 20 views, same
//             camera and σ; the board's std is the empirical std of OpenCV's
//             calibrateCamera over Monte-Carlo noise draws at fixed views;
//   tip σ     the predicted 1σ tip uncertainty in base coordinates, median over
//             a common workspace of 500 visible configurations;
//   held-out  over DRAWS noise draws, each calibrated from the nominal rig, on
//             200 common held-out configurations: the mean of the median
//             distance of the arm model's tip to the tip triangulated from
//             noisy images by the calibrated cameras (what validation measures;
//             its floor is the triangulation's own noise), and to the true tip
//             (the accuracy itself);
//   mc        over the same draws, the empirical std over the predicted one
//             (min–max over the free parameters) and the largest |mean error|
//             in std.
// Then the planning time for N = 200 from 10⁵ candidates.
//
// Usage: autocal_bench_plan [DRAWS=50] [CANDIDATES=100000]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "base/numbers.h"
#include "bench/board.h"
#include "bench/experiment.h"
#include "model/loop.h"
#include "plan/planner.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "solver/validation.h"

namespace {

using namespace autocal;

constexpr double kSigma = 0.05;  // px per image coordinate, as the tracker measures (docs/TRACKER.md)


struct Row {
  std::string design;
  int n = 0, seen = 0;
  double board_ratio = 0;
  std::string board_worst;
  double tip_sigma_mm = 0, heldout_mm = 0, true_mm = 0;
  double mc_lo = 0, mc_hi = 0, mc_bias = 0;
  bool mc = false;
  std::vector<double> std_dev;  // the Cramér–Rao std of every free parameter
};

Row Evaluate(const std::string& name, const config::Experiment& e, const std::vector<Eigen::VectorXd>& configs,
             const std::vector<double>& board, const std::vector<Eigen::VectorXd>& workspace,
             const std::vector<Eigen::VectorXd>& heldout, int draws) {
  const model::Rig& truth = e.simulation()->truth;
  Row row;
  row.design = name;
  row.n = static_cast<int>(configs.size());
  const auto seen = sim::VisibleSamples(sim::SimulateSamples(truth, configs, {}));
  row.seen = static_cast<int>(seen.size());
  const Eigen::MatrixXd cov = bench::CramerRaoCovariance(truth, configs, kSigma);
  const std::vector<int> free = truth.params.FreeIndices();
  for (int c = 0; c < static_cast<int>(free.size()); ++c) row.std_dev.push_back(std::sqrt(cov(c, c)));
  // The worst intrinsic ratio to the board.
  for (int i = 0; i < 6; ++i) {
    const int index = truth.params.Find(std::string("left.") + bench::kBoardIntrinsics[i]);
    const auto it = std::find(free.begin(), free.end(), index);
    if (it == free.end()) continue;
    const double ratio = std::sqrt(cov(it - free.begin(), it - free.begin())) / board[i];
    if (ratio > row.board_ratio) row.board_ratio = ratio, row.board_worst = bench::kBoardIntrinsics[i];
  }
  // Tip uncertainty over the common workspace (arm block of the covariance).
  const model::LoopModel model(truth.layout);
  const Eigen::VectorXd v = truth.params.Values();
  std::vector<int> column_of(v.size(), -1);
  for (size_t c = 0; c < free.size(); ++c) column_of[free[c]] = static_cast<int>(c);
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jp(3, free.size());
  std::vector<double> radii;
  for (const Eigen::VectorXd& q : workspace) {
    model.Tip(v.data(), q.data(), jp.data(), column_of.data(), static_cast<int>(free.size()));
    radii.push_back(std::sqrt((jp * cov * jp.transpose()).trace()));
  }
  row.tip_sigma_mm = 1000 * Median(radii);
  // Monte Carlo: DRAWS noise draws, each calibrated from the nominal rig and
  // judged on the held-out set; and does the predicted std hold for this
  // (possibly more nonlinear) set?
  const solver::CalibrationOptions& options = e.calibration;
  const auto held = sim::VisibleSamples(sim::SimulateSamples(truth, heldout, {kSigma, 8}));
  std::vector<Eigen::VectorXd> estimates;
  double sum_heldout = 0, sum_true = 0;
  for (int t = 0; t < draws; ++t) {
    const auto samples = sim::VisibleSamples(sim::SimulateSamples(truth, configs, {kSigma, 1000u + t}));
    const solver::CalibrationResult d = solver::Calibrate(e.rig, samples, options);
    if (!d.IsSolutionUsable()) continue;
    Eigen::VectorXd x(free.size());
    for (size_t c = 0; c < free.size(); ++c) x[c] = d.rig.params[free[c]].value;
    estimates.push_back(x);
    const Eigen::VectorXd est = d.rig.params.Values();
    const model::LoopModel fitted(d.rig.layout);
    std::vector<double> errors, true_errors;
    for (const model::Sample& s : held) {
      const Eigen::Vector3d arm_tip = fitted.Tip(est.data(), s.readings.data());
      Eigen::Vector3d x3;
      if (solver::Triangulate(fitted, est.data(), s, arm_tip, &x3)) errors.push_back((x3 - arm_tip).norm());
      true_errors.push_back((model.Tip(v.data(), s.readings.data()) - arm_tip).norm());
    }
    sum_heldout += Median(errors), sum_true += Median(true_errors);
  }
  const int n_ok = static_cast<int>(estimates.size());
  row.heldout_mm = n_ok ? 1000 * sum_heldout / n_ok : NAN;
  row.true_mm = n_ok ? 1000 * sum_true / n_ok : NAN;
  if (n_ok > 1) {
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(free.size()), var = Eigen::VectorXd::Zero(free.size());
    for (const auto& x : estimates) mean += x;
    mean /= n_ok;
    for (const auto& x : estimates) var += (x - mean).cwiseAbs2();
    var /= n_ok - 1;
    row.mc_lo = 1e9, row.mc_hi = 0, row.mc_bias = 0;
    for (size_t c = 0; c < free.size(); ++c) {
      const double predicted = std::sqrt(cov(c, c));
      const double ratio = std::sqrt(var[c]) / predicted;
      row.mc_lo = std::min(row.mc_lo, ratio), row.mc_hi = std::max(row.mc_hi, ratio);
      row.mc_bias = std::max(row.mc_bias, std::abs(mean[c] - truth.params[free[c]].value) / predicted);
    }
    row.mc = true;
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const int draws = argc > 1 ? std::atoi(argv[1]) : 50;
  const int candidates = argc > 2 ? std::atoi(argv[2]) : 100000;
  std::printf("σ = %.2f px; Monte-Carlo draws %d; %d candidates\n\n", kSigma, draws, candidates);
  for (const char* config : {"default.yaml", "stereo_arm6.yaml"}) {
    config::Experiment e;
    if (!bench::LoadSimulatedExperiment(0, nullptr, 1, config, &e)) return 2;
    const std::vector<double> board = bench::BoardStd(e.simulation()->truth, "left", 200, kSigma);
    std::printf("## %s\n\nchecker board (9×6, 20 views, calibrateCamera, 200 draws), std of", config);
    for (int i = 0; i < 6; ++i) std::printf(" %s %.3g", bench::kBoardIntrinsics[i], board[i]);
    std::printf("\n\n| design | N | seen by the truth | worst intrinsic std / board | tip σ (mm, median) | held-out tip "
                "error, triangulated (mm) | against the true tip (mm) | MC emp/pred std | MC max "
                "\\|bias\\|/std |\n|---|---|---|---|---|---|---|---|---|\n");
    plan::Options options = e.plan;
    options.candidates = candidates;
    options.count = 500;
    plan::Planner pool(e.rig, options);
    if (!pool.ok()) {
      std::fprintf(stderr, "%s: %s\n", config, pool.message().c_str());
      return 1;
    }
    const std::vector<Eigen::VectorXd> workspace = pool.RandomDesign(500, 101).configurations;
    const std::vector<Eigen::VectorXd> heldout = pool.RandomDesign(200, 102).configurations;
    std::vector<std::string> per_parameter;
    for (int n : {30, 60, 100, 200}) {
      options.count = n;
      plan::Planner planner(e.rig, options);
      const plan::Plan random = planner.RandomDesign(n, 5);
      const plan::Plan planned = planner.Batch();
      std::vector<double> random_std;
      for (const auto& [label, plan] : {std::pair<const char*, const plan::Plan*>{"random", &random},
                                        {"planned", &planned}}) {
        const Row r = Evaluate(label, e, plan->configurations, board, workspace, heldout, draws);
        if (random_std.empty()) {
          random_std = r.std_dev;
        } else {
          // Every free parameter's std, planned over random.
          std::vector<double> ratio;
          for (size_t c = 0; c < r.std_dev.size(); ++c) ratio.push_back(r.std_dev[c] / random_std[c]);
          const auto [lo, hi] = std::minmax_element(ratio.begin(), ratio.end());
          char line[200];
          std::snprintf(line, sizeof line,
                        "- N = %d: every free parameter's std, planned over random: median %.2f, %.2f–%.2f, "
                        "smaller for %d of %zu",
                        n, Median(ratio), *lo, *hi,
                        static_cast<int>(std::count_if(ratio.begin(), ratio.end(), [](double x) { return x < 1; })),
                        ratio.size());
          per_parameter.push_back(line);
        }
        std::printf("| %s | %d | %d | %.2f (%s) | %.3g | %.3g | %.3g |", r.design.c_str(), r.n, r.seen, r.board_ratio,
                    r.board_worst.c_str(), r.tip_sigma_mm, r.heldout_mm, r.true_mm);
        if (r.mc) std::printf(" %.2f–%.2f | %.2f |\n", r.mc_lo, r.mc_hi, r.mc_bias);
        else std::printf(" | |\n");
        std::fflush(stdout);
      }
    }
    std::printf("\n");
    for (const std::string& line : per_parameter) std::printf("%s\n", line.c_str());
    std::printf("\n");
  }
  // Planning time: 200 configurations from 100 000 candidates.
  config::Experiment e;
  if (!bench::LoadSimulatedExperiment(0, nullptr, 1, "default.yaml", &e)) return 2;
  plan::Options options = e.plan;
  options.count = 200;
  options.candidates = 100000;
  const auto t0 = std::chrono::steady_clock::now();
  const plan::Plan plan = plan::PlanConfigurations(e.rig, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("planning N = 200 from 10^5 candidates (default rig, %d threads): %.2f s (%s)\n", options.num_threads,
              seconds, plan.summary.message.c_str());
  return 0;
}
