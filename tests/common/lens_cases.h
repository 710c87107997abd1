// Rigs whose cameras are each of the lens models (model/camera.h), with
// truths and planned configurations, for the model-choice test and bench:
// the data of one model, fitted with every model (solver/model_choice.h).
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "config/experiment.h"
#include "model/rig.h"
#include "plan/planner.h"
#include "sim/samples.h"
#include "solver/calibration.h"

namespace autocal::testing {

struct LensCase {
  std::string label;  // the candidate that is right: DefaultLensCandidates()'s label
  config::Experiment experiment;  // its solver options and plan
  model::Rig nominal, truth;
  std::vector<Eigen::VectorXd> configurations;
};

// Both cameras of `rig` of `model`, their f scaled by `f_scale` and their
// lens coefficients (those after f aspect u_off v_off, in the model's
// order) set.
inline model::Rig WithLens(const model::Rig& rig, model::CameraModel m, double f_scale,
                           const std::vector<double>& lens, double image_circle) {
  model::RigLayout layout = rig.layout;
  layout.left.model = layout.right.model = m;
  layout.left.image_circle = layout.right.image_circle = image_circle;
  model::Rig out = model::WithLayout(rig, layout);
  for (const char* camera : {"left", "right"}) {
    const int first = out.params.CameraIndex(camera, model::kF);
    out.params[first].value *= f_scale;
    for (size_t i = 0; i < lens.size(); ++i) out.params[first + model::kK1 + i].value = lens[i];
  }
  return out;
}

// The four lenses: the default rig's pinhole (k1 k2), and on the wide head
// of samples/fisheye_head.yaml a wide rational lens (f 300, 800×800, no
// image circle: out to 62° in the corners), an equidistant fisheye with all
// four coefficients and a double sphere, both 185° in a 390 px circle.
// `only`: the cases of those labels alone (planning each takes a second or
// two, fifteen times that under the sanitizers).
inline std::vector<LensCase> LensCases(const std::vector<std::string>& only = {}) {
  using model::CameraModel;
  auto load = [](const std::string& name) {
    config::Experiment e;
    config::InputError error;
    config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/" + name, &e, &error);
    return e;
  };
  std::vector<LensCase> cases;
  auto add = [&](const std::string& label, const config::Experiment& e, CameraModel m, double f,
                 const std::vector<double>& lens, double circle) {
    if (!only.empty() && std::find(only.begin(), only.end(), label) == only.end()) return;
    LensCase c;
    c.label = label;
    c.experiment = e;
    // f scaled from the sample's nominal f, the truth keeping its error on it.
    const double scale = f > 0 ? f / e.rig.params[e.rig.params.CameraIndex("left", model::kF)].value : 1;
    c.nominal = m == CameraModel::kPinholeOpenCv ? e.rig : WithLens(e.rig, m, scale, lens, circle);
    c.truth = m == CameraModel::kPinholeOpenCv ? e.simulation()->truth
                                              : WithLens(e.simulation()->truth, m, scale, lens, circle);
    c.configurations = plan::PlanConfigurations(c.nominal, e.plan).configurations;
    cases.push_back(std::move(c));
  };
  const config::Experiment pinhole = load("default.yaml"), wide = load("fisheye_head.yaml");
  add("pinhole k1 k2", pinhole, CameraModel::kPinholeOpenCv, 0, {}, 0);
  add("rational k1–k6", wide, CameraModel::kRationalOpenCv, 300, {0.31, 0.05, 0, 0, 0, 0.56, 0.1, 0.01}, 0);
  add("equidistant k1–k4", wide, CameraModel::kEquidistant, 237, {0.05, -0.03, 0.008, -0.001}, 390);
  add("double sphere", wide, CameraModel::kDoubleSphere, 200, {-0.2, 0.6}, 390);
  return cases;
}

// One draw of a case's samples: its configurations seen through its truth
// with noise of `sigma` px.
inline std::vector<model::Sample> LensSamples(const LensCase& c, double sigma, std::uint64_t seed) {
  return sim::VisibleSamples(sim::SimulateSamples(c.truth, c.configurations, {sigma, seed}));
}

// What `check --models` compares from: the case's own calibration of the
// samples from its nominal rig (the nominal rig where that fails).
inline model::Rig LensStart(const LensCase& c, const std::vector<model::Sample>& samples) {
  const solver::CalibrationResult r = solver::Calibrate(c.nominal, samples, c.experiment.calibration);
  return r.IsSolutionUsable() ? r.rig : c.nominal;
}

}  // namespace autocal::testing
