// autocal's solver against the one a user would assemble from Ceres: the
// stereo_arm6 problem at m = 10³, 10⁴, 10⁵ configurations,
// the same image-space residual (the same chains, evaluated here on Ceres Jets
// for automatic differentiation), the same start (the nominal rig), the same
// tolerances and thread count; Ceres with DENSE_QR and DENSE_NORMAL_CHOLESKY.
// Prints time per solve, iterations, final cost, the cost agreement and the
// speed-up over the faster Ceres setting. Built only when Ceres is installed.
//
// Usage: autocal_bench_ceres [--quick]   (--quick: m = 10³, 10⁴ only)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include <ceres/ceres.h>

#include "config/experiment.h"
#include "model/chain.h"
#include "model/loop.h"
#include "sim/samples.h"
#include "solver/calibration.h"

namespace {

using namespace autocal;
using Clock = std::chrono::steady_clock;
constexpr int kFree = 52;  // stereo_arm6's free parameters

// root_from_end of a chain and the tip, on any scalar type (the model's
// factor list, evaluated the plain way: the formulation Ceres users write).
template <typename T>
void Apply(const model::Chain& chain, const T* full, const double* readings, T R[9], T t[3]) {
  for (int i = 0; i < 9; ++i) R[i] = T(i % 4 == 0 ? 1.0 : 0.0);
  t[0] = t[1] = t[2] = T(0.0);
  for (const model::Elementary& e : chain.elements()) {
    T q = full[e.param];
    if (e.reading >= 0) q += T(readings[e.reading]);
    q *= T(e.sign);
    const int axis = e.motion == model::Motion::kRotX || e.motion == model::Motion::kTransX ? 0
                     : e.motion == model::Motion::kRotY                                     ? 1
                                                                                            : 2;
    const bool rotation = e.motion == model::Motion::kRotX || e.motion == model::Motion::kRotY ||
                          e.motion == model::Motion::kRotZ;
    if (!rotation) {
      for (int r = 0; r < 3; ++r) t[r] += q * R[3 * r + axis];
    } else {
      const T c = cos(q), s = sin(q);
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (int r = 0; r < 3; ++r) {
        const T ca = R[3 * r + a], cb = R[3 * r + b];
        R[3 * r + a] = c * ca + s * cb;
        R[3 * r + b] = c * cb - s * ca;
      }
    }
  }
}

template <typename T>
void ProjectT(const T* k, const T p[3], T uv[2]) {
  const T xn = -p[0] / p[2], yn = p[1] / p[2];
  const T r2 = xn * xn + yn * yn;
  const T radial = T(1.0) + r2 * (k[model::kK1] + r2 * (k[model::kK2] + r2 * k[model::kK3]));
  const T xd = xn * radial + T(2.0) * k[model::kP1] * xn * yn + k[model::kP2] * (r2 + T(2.0) * xn * xn);
  const T yd = yn * radial + k[model::kP1] * (r2 + T(2.0) * yn * yn) + T(2.0) * k[model::kP2] * xn * yn;
  uv[0] = k[model::kF] * xd - k[model::kUOff];
  uv[1] = k[model::kF] * k[model::kAspect] * yd - k[model::kVOff];
}

struct ImageResidual {
  const model::Chain *arm, *left, *right;
  const Eigen::VectorXd* fixed;
  const std::vector<int>* free;
  int left_k, right_k;
  model::Sample s;

  template <typename T>
  bool operator()(const T* x, T* r) const {
    T full[128];
    for (int i = 0; i < fixed->size(); ++i) full[i] = T((*fixed)[i]);
    for (size_t c = 0; c < free->size(); ++c) full[(*free)[c]] = x[c];
    const double* q = s.readings.data();
    T Ra[9], ta[3], Rl[9], tl[3], Rr[9], tr[3];
    Apply(*arm, full, q, Ra, ta);
    Apply(*left, full, q, Rl, tl);
    Apply(*right, full, q, Rr, tr);
    T pl[3], pr[3];
    for (int i = 0; i < 3; ++i) {  // camera_from_base = Rᵀ(p − t)
      pl[i] = Rl[i] * (ta[0] - tl[0]) + Rl[3 + i] * (ta[1] - tl[1]) + Rl[6 + i] * (ta[2] - tl[2]);
      pr[i] = Rr[i] * (ta[0] - tr[0]) + Rr[3 + i] * (ta[1] - tr[1]) + Rr[6 + i] * (ta[2] - tr[2]);
    }
    T uvl[2], uvr[2];
    ProjectT(full + left_k, pl, uvl);
    ProjectT(full + right_k, pr, uvr);
    r[0] = uvl[0] - s.u_left;
    r[1] = uvl[1] - s.v_left;
    r[2] = uvr[0] - s.u_right;
    r[3] = uvr[1] - s.v_right;
    return true;
  }
};

// The model's chains, built the way LoopModel builds them.
struct Chains {
  model::Chain arm, left, right;
  explicit Chains(const model::Rig& rig) {
    const auto& L = rig.layout;
    const int n = L.NumJoints();
    for (int j = 0; j <= n; ++j) arm.AppendLink(rig.params, "arm", j, L.arm[j], j == 0 ? -1 : j - 1, false);
    left.AppendLink(rig.params, "head", 2, L.head[2], n + 1, false);
    left.AppendLink(rig.params, "head", 3, L.head[3], -1, false);
    right.AppendLink(rig.params, "head", 1, L.head[1], n, true);
    right.AppendLink(rig.params, "head", 0, L.head[0], -1, true);
  }
};

struct Outcome {
  double seconds, cost;
  int iterations;
  bool ok;
};

Outcome SolveCeres(const model::Rig& start, const std::vector<model::Sample>& samples,
                   const solver::Options& ours, ceres::LinearSolverType linear) {
  const Chains chains(start);
  const Eigen::VectorXd fixed = start.params.Values();
  const std::vector<int> free = start.params.FreeIndices();
  std::vector<double> x(free.size());
  for (size_t c = 0; c < free.size(); ++c) x[c] = fixed[free[c]];
  const auto t0 = Clock::now();
  ceres::Problem problem;
  for (const model::Sample& s : samples) {
    auto* f = new ImageResidual{&chains.arm, &chains.left, &chains.right, &fixed, &free,
                                start.params.CameraIndex("left", model::kF),
                                start.params.CameraIndex("right", model::kF), s};
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ImageResidual, 4, kFree>(f), nullptr, x.data());
  }
  ceres::Solver::Options o;
  o.linear_solver_type = linear;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.max_num_iterations = ours.max_iterations;
  o.function_tolerance = ours.function_tolerance;
  o.parameter_tolerance = ours.parameter_tolerance;
  o.gradient_tolerance = 1e-30;  // autocal's test is scale-free; let the other two decide
  o.num_threads = ours.num_threads;
  o.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return {seconds, summary.final_cost, static_cast<int>(summary.iterations.size()) - 1, summary.IsSolutionUsable()};
}

Outcome SolveAutocal(const model::Rig& start, const std::vector<model::Sample>& samples,
                     const solver::CalibrationOptions& options) {
  const auto t0 = Clock::now();
  const solver::CalibrationResult r = solver::Calibrate(start, samples, options);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return {seconds, r.final_cost, r.iterations, r.IsSolutionUsable()};
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  config::Experiment e;
  config::InputError error;
  if (!config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/stereo_arm6.yaml", &e, &error)) {
    std::fprintf(stderr, "%s\n", error.Format().c_str());
    return 2;
  }
  if (e.rig.params.NumFree() != kFree) {
    std::fprintf(stderr, "stereo_arm6 has %d free parameters, this bench is built for %d\n",
                 e.rig.params.NumFree(), kFree);
    return 2;
  }
  solver::CalibrationOptions options = e.calibration;
  const std::vector<std::pair<double, double>> ranges = sim::ReadingRanges(e.simulation()->configurations);
  std::printf("stereo_arm6, %d free parameters, image-space residual, start = nominal rig, %d threads, "
              "function_tolerance %g, parameter_tolerance %g, max %d iterations\n",
              kFree, options.solver.num_threads, options.solver.function_tolerance,
              options.solver.parameter_tolerance, options.solver.max_iterations);
  std::printf("%8s  %-24s %10s %6s %20s %12s %9s\n", "m", "solver", "time[s]", "iters", "final cost",
              "rel. diff", "speed-up");
  std::vector<int> sizes{1000, 10000};
  if (!quick) sizes.push_back(100000);
  for (int m : sizes) {
    const auto configs = sim::RandomVisibleConfigurations(e.simulation()->truth, ranges, m, 5, 20.0);
    const auto samples = sim::VisibleSamples(sim::SimulateSamples(e.simulation()->truth, configs, {0.3, 9}));
    const Outcome ours = SolveAutocal(e.rig, samples, options);
    const Outcome qr = SolveCeres(e.rig, samples, options.solver, ceres::DENSE_QR);
    const Outcome chol = SolveCeres(e.rig, samples, options.solver, ceres::DENSE_NORMAL_CHOLESKY);
    const double best = std::min(qr.seconds, chol.seconds);
    auto row = [&](const char* name, const Outcome& o, bool is_ours) {
      std::printf("%8d  %-24s %10.3f %6d %20.12g %12.2e %9s\n", m, name, o.seconds, o.iterations, o.cost,
                  std::abs(o.cost - ours.cost) / ours.cost, o.ok ? (is_ours ? "" : "") : "FAILED");
      if (is_ours) std::printf("%*s%.1fx faster than the faster Ceres setting\n", 68, "", best / ours.seconds);
    };
    row("autocal LM", ours, true);
    row("Ceres DENSE_QR", qr, false);
    row("Ceres DENSE_NORMAL_CHOL.", chol, false);
    std::fflush(stdout);
  }
  return 0;
}
