// The benches' one way to load their experiment: argv[index] or a config in
// samples/, which must simulate (data.simulate); a message on stderr if not.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "config/experiment.h"
#include "model/loop.h"
#include "plan/planner.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "solver/problem.h"
#include "base/numbers.h"

namespace autocal::bench {

inline bool LoadSimulatedExperiment(int argc, char** argv, int index, const char* default_config,
                                    config::Experiment* e) {
  const std::string path =
      argc > index ? argv[index] : std::string(AUTOCAL_SOURCE_DIR) + "/samples/" + default_config;
  config::InputError error;
  if (!config::LoadExperiment(path, e, &error)) {
    std::fprintf(stderr, "%s\n", error.Format().c_str());
    return false;
  }
  if (!e->simulation()) {
    std::fprintf(stderr, "%s: the bench needs a config with data.simulate.\n", path.c_str());
    return false;
  }
  // The benches draw samples with Gaussian noise, for which least squares is
  // the efficient estimator: a config's robust loss (tuned to tracked tips'
  // heavy tails) is set aside.
  e->calibration.solver.loss = {};
  // Planned configurations (data.simulate.plan) are planned here, as `run` does.
  auto* sim = std::get_if<config::SimulateSpec>(&e->data);
  if (sim->planned && sim->configurations.empty()) {
    const plan::Plan plan = plan::PlanConfigurations(e->rig, e->plan);
    if (!plan.summary.ok) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), plan.summary.message.c_str());
      return false;
    }
    sim->configurations = plan.configurations;
  }
  return true;
}

// The Cramér–Rao covariance of the free parameters, σ²(JᵀJ)⁻¹ with J the
// image-space Jacobian at the truth: over given samples, their weights applied
// (σ is then that of a weight-1 sample, model::WeightBySigma), or over the
// configurations the truth sees.
inline Eigen::MatrixXd CramerRaoCovariance(const model::Rig& truth, const std::vector<model::Sample>& samples,
                                           double sigma) {
  const model::LoopModel loop(truth.layout);
  solver::CalibrationProblem problem(loop, truth.params, samples, model::ResidualKind::kImage);
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  solver::StackResiduals(problem, problem.FreeValues(), &r, &J);
  Eigen::MatrixXd cov;
  solver::Covariance(J.transpose() * J, sigma * sigma, &cov);
  return cov;
}
inline Eigen::MatrixXd CramerRaoCovariance(const model::Rig& truth, const std::vector<Eigen::VectorXd>& configs,
                                           double sigma) {
  return CramerRaoCovariance(truth, sim::VisibleSamples(sim::SimulateSamples(truth, configs, {})), sigma);
}

// Its std: sqrt(diag).
inline Eigen::VectorXd CramerRaoStd(const model::Rig& truth, const std::vector<Eigen::VectorXd>& configs,
                                    double sigma) {
  return CramerRaoCovariance(truth, configs, sigma).diagonal().cwiseSqrt();
}

}  // namespace autocal::bench
