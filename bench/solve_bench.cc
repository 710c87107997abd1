// Solver benchmarks, printed as a table:
//  * the paper's Section 5 solve from φ0 (median of many runs);
//  * a six-joint arm with 2-D cameras (tests/common/rigs.h StereoArm6Rig) at
//    m = 10², 10³, 10⁴, 10⁵ configurations, image-space residual, from the
//    nominal rig to a truth that differs by σ = 1 mm / 1 mrad / 1 % f, 0.3 px noise.
// The baseline measured in the same run is one evaluation pass (residuals and
// normal equations over all m samples): "solve/eval" says how many such passes
// a solve costs, "ns/config/iter" shows the linear growth in m.
//
// Usage: autocal_bench_solve [--quick]   (--quick: m up to 10⁴, fewer repeats)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "base/numbers.h"
#include "solver/calibration.h"
#include "tests/common/rigs.h"

namespace {

using namespace autocal;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// One evaluation pass: JᵀJ, Jᵀr and the cost over all samples at the start.
double EvalPassSeconds(const model::Rig& start, const std::vector<model::Sample>& samples,
                       const solver::Options& options, int repeats) {
  const model::LoopModel loop(start.layout);
  solver::CalibrationProblem problem(loop, start.params, samples, model::ResidualKind::kImage);
  const Eigen::VectorXd x = problem.FreeValues();
  std::vector<double> t;
  for (int r = 0; r < repeats; ++r) {
    double cost;
    Eigen::MatrixXd H;
    Eigen::VectorXd g;
    const auto a = Clock::now();
    solver::Linearize(problem, x, options, &cost, &H, &g);
    t.push_back(Seconds(a, Clock::now()));
  }
  return Median(t);
}

void PrintHeader() {
  std::printf("%-22s %8s %6s %6s %11s %12s %10s %10s %14s %12s\n", "case", "m", "free", "iters",
              "solve[ms]", "per-iter[ms]", "eval[ms]", "solve/eval", "ns/config/iter",
              "cost/config");
}

void PrintRow(const char* name, int m, int free, const solver::CalibrationResult& r, double solve,
              double eval) {
  std::printf("%-22s %8d %6d %6d %11.3f %12.4f %10.4f %10.1f %14.1f %12.4g   %s\n", name, m, free,
              r.iterations, solve * 1e3, solve * 1e3 / r.iterations, eval * 1e3, solve / eval,
              solve * 1e9 / r.iterations / m, r.final_cost / m, solver::StatusNames()(r.status));
}

model::Rig PerturbedTruth(const model::Rig& nominal, std::uint64_t seed) {
  model::Rig truth = nominal;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < truth.params.size(); ++i) {
    model::Parameter& p = truth.params[i];
    if (!p.free) continue;
    if (p.name.size() > 2 && p.name.compare(p.name.size() - 2, 2, ".f") == 0) p.value *= 1 + 0.01 * g(rng);
    else if (p.name.find(".u_off") != std::string::npos || p.name.find(".v_off") != std::string::npos)
      p.value += 3.0 * g(rng);
    else if (p.name.find(".aspect") != std::string::npos) p.value += 0.002 * g(rng);
    else if (p.is_length) p.value += 0.001 * g(rng);
    else p.value += 0.001 * g(rng);
  }
  return truth;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  solver::CalibrationOptions options;
  std::printf("autocal solver benchmark (image-space LM, %d threads for m ≥ %d per thread)\n",
              options.solver.num_threads, options.solver.min_blocks_per_thread);
  PrintHeader();

  {  // Section 5.
    const auto samples = testing::PaperSamples();
    const model::Rig start = testing::PaperRig(testing::PaperStart());
    const int repeats = quick ? 20 : 200;
    std::vector<double> times;
    solver::CalibrationResult r;
    for (int k = 0; k < repeats; ++k) {
      const auto a = Clock::now();
      r = solver::Calibrate(start, samples, options);
      times.push_back(Seconds(a, Clock::now()));
    }
    const double eval = EvalPassSeconds(start, samples, options.solver, repeats);
    PrintRow("section5 (median)", static_cast<int>(samples.size()), static_cast<int>(r.free.size()),
             r, Median(times), eval);
  }

  const model::Rig nominal = testing::StereoArm6Rig();
  const model::Rig truth = PerturbedTruth(nominal, 42);
  std::vector<int> sizes{100, 1000, 10000};
  if (!quick) sizes.push_back(100000);
  for (int m : sizes) {
    const auto configs = testing::StereoArm6Configurations(truth, m, 7);
    const auto samples = sim::VisibleSamples(sim::SimulateSamples(truth, configs, {0.3, 11}));
    const int repeats = m <= 1000 ? (quick ? 5 : 21) : (m <= 10000 ? (quick ? 3 : 5) : 3);
    std::vector<double> times;
    solver::CalibrationResult r;
    for (int k = 0; k < repeats; ++k) {
      const auto a = Clock::now();
      r = solver::Calibrate(nominal, samples, options);
      times.push_back(Seconds(a, Clock::now()));
    }
    const double eval = EvalPassSeconds(nominal, samples, options.solver, std::max(3, repeats));
    char name[64];
    std::snprintf(name, sizeof name, "arm6 (median of %d)", repeats);
    PrintRow(name, m, static_cast<int>(r.free.size()), r, Median(times), eval);
  }

  // The lens's cost: the same rig and samples' geometry with k1 k2 free,
  // through the pinhole and through the equidistant fisheye (model/camera.h),
  // each solve timed against the pinhole's in the same run.
  std::printf("\nlens models, k1 k2 free (ratio: solve time over the pinhole's at the same m)\n");
  for (int m : std::vector<int>{10000, quick ? 10000 : 100000}) {
    double pinhole_solve = 0;
    for (const model::CameraModel lens : {model::CameraModel::kPinholeOpenCv, model::CameraModel::kEquidistant}) {
      model::RigLayout layout = nominal.layout;
      layout.left.model = layout.right.model = lens;
      model::Rig start = model::WithLayout(nominal, layout);
      for (const char* camera : {"left", "right"})
        for (const char* k : {".k1", ".k2"}) {
          model::Parameter& p = start.params[start.params.Find(camera + std::string(k))];
          p.value = lens == model::CameraModel::kEquidistant ? (k[2] == '1' ? 0.02 : -0.005) : (k[2] == '1' ? -0.25 : 0.1);
          p.free = true;
        }
      const model::Rig lens_truth = PerturbedTruth(start, 43);
      const auto configs = testing::StereoArm6Configurations(lens_truth, m, 8);
      const auto samples = sim::VisibleSamples(sim::SimulateSamples(lens_truth, configs, {0.3, 12}));
      std::vector<double> times;
      solver::CalibrationResult r;
      for (int k = 0; k < 3; ++k) {
        const auto a = Clock::now();
        r = solver::Calibrate(start, samples, options);
        times.push_back(Seconds(a, Clock::now()));
      }
      const double solve = Median(times);
      if (lens == model::CameraModel::kPinholeOpenCv) pinhole_solve = solve;
      char name[64];
      std::snprintf(name, sizeof name, "%s (ratio %.2f)", model::CameraModelNames()(lens), solve / pinhole_solve);
      PrintRow(name, static_cast<int>(samples.size()), static_cast<int>(r.free.size()), r, solve,
               EvalPassSeconds(start, samples, options.solver, 3));
    }
  }
  return 0;
}
