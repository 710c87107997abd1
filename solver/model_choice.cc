#include "solver/model_choice.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "base/numbers.h"

namespace autocal::solver {

const std::vector<LensCandidate>& DefaultLensCandidates() {
  using model::CameraModel;
  static const std::vector<LensCandidate> candidates{
      {"pinhole k1 k2", CameraModel::kPinholeOpenCv, {"k1", "k2"}},
      {"pinhole k1 k2 k3", CameraModel::kPinholeOpenCv, {"k1", "k2", "k3"}},
      {"rational k1–k6", CameraModel::kRationalOpenCv, {"k1", "k2", "k3", "k4", "k5", "k6"}},
      {"equidistant k1–k4", CameraModel::kEquidistant, {"k1", "k2", "k3", "k4"}},
      {"double sphere", CameraModel::kDoubleSphere, {"xi", "alpha"}},
  };
  return candidates;
}

std::vector<LensCandidate> LensCandidatesFor(const model::Rig& rig) {
  std::vector<LensCandidate> out;
  // One camera's model and the lens coefficients it frees, in the model's order.
  auto own = [&](const char* camera) {
    LensCandidate c;
    c.model = rig.layout.CameraOf(camera).model;
    for (const std::string& name : model::LensParameterNames(rig.layout, camera))
      if (rig.params[rig.params.Find(name)].free) c.free.push_back(name.substr(name.find('.') + 1));
    return c;
  };
  LensCandidate configured = own("left");
  const LensCandidate right = own("right");
  const bool shared = configured.model == right.model && configured.free == right.free;
  const bool known = std::any_of(DefaultLensCandidates().begin(), DefaultLensCandidates().end(), [&](const LensCandidate& d) {
    return d.model == configured.model && d.free == configured.free;
  });
  if (shared && !known) {
    switch (configured.model) {
      case model::CameraModel::kPinholeOpenCv: configured.label = "pinhole"; break;
      case model::CameraModel::kRationalOpenCv: configured.label = "rational"; break;
      case model::CameraModel::kEquidistant: configured.label = "equidistant"; break;
      case model::CameraModel::kDoubleSphere: configured.label = "double sphere"; break;
    }
    for (const std::string& k : configured.free) configured.label += " " + k;
    if (configured.free.empty()) configured.label += " (no coefficient)";
    configured.label += " as configured";
    out.push_back(configured);
  }
  out.insert(out.end(), DefaultLensCandidates().begin(), DefaultLensCandidates().end());
  return out;
}

namespace {

// A lens coefficient's neutral value (`name` within its model: "k1",
// "alpha"): 0, but the double sphere's α ½, where it images near the axis
// as the pinhole does.
double Neutral(const std::string& name) { return name == "alpha" ? 0.5 : 0.0; }

// Whether a coefficient of one name means the same in both models: in one
// model, or between the pinhole and the rational (OpenCV's k1 k2 p1 p2 k3).
bool SameLens(model::CameraModel a, model::CameraModel b) {
  auto opencv = [](model::CameraModel m) {
    return m == model::CameraModel::kPinholeOpenCv || m == model::CameraModel::kRationalOpenCv;
  };
  return a == b || (opencv(a) && opencv(b));
}

// `start` with both cameras of the candidate's model: f aspect u_off v_off
// and everything else kept, the candidate's coefficients free and the
// others fixed at 0. A coefficient the start's lens has with the same
// meaning keeps its value (the rational refitted from the pinhole's k1 k2
// k3, not from 0, where its numerator and denominator are one direction);
// the rest start neutral (0; the double sphere's α ½).
model::Rig CandidateRig(const model::Rig& start, const LensCandidate& c) {
  model::RigLayout layout = start.layout;
  layout.left.model = layout.right.model = c.model;
  model::Rig rig = model::WithLayout(start, layout);
  for (const char* camera : {"left", "right"}) {
    const bool same = SameLens(start.layout.CameraOf(camera).model, c.model);
    for (const std::string& name : model::LensParameterNames(rig.layout, camera)) {
      model::Parameter& p = rig.params[rig.params.Find(name)];
      const std::string own = name.substr(name.find('.') + 1);
      p.free = std::find(c.free.begin(), c.free.end(), own) != c.free.end();
      if (!same || start.params.Find(name) < 0 || !p.free) p.value = Neutral(own);
      p.prior_sigma = 0;
    }
  }
  return rig;
}

// UTF-8 characters in s.
size_t Chars(const std::string& s) {
  size_t chars = 0;
  for (unsigned char c : s) chars += (c & 0xC0) != 0x80;
  return chars;
}

std::string Px(double x) { return std::isfinite(x) ? FormatNumber(x, 3) + " px" : "—"; }

// The candidate `with` is `without` and more coefficients of one model.
bool Extends(const LensCandidate& with, const LensCandidate& without) {
  if (with.model != without.model || with.free.size() <= without.free.size()) return false;
  for (const std::string& k : without.free)
    if (std::find(with.free.begin(), with.free.end(), k) == with.free.end()) return false;
  return true;
}

}  // namespace

ModelChoice CompareLensModels(const model::Rig& start, const std::vector<model::Sample>& samples,
                              const CalibrationOptions& options, int folds,
                              const std::vector<LensCandidate>& candidates,
                              const std::function<void(const std::string&)>& progress) {
  ModelChoice out;
  // A lens refitted from far off (a fisheye's samples through a pinhole)
  // creeps: three times the config's iterations before it is said not to fit.
  CalibrationOptions o = options;
  o.solver.max_iterations = 3 * options.solver.max_iterations;
  for (const LensCandidate& c : candidates) {
    if (progress) progress(c.label);
    LensFit fit;
    fit.candidate = c;
    fit.result = Calibrate(CandidateRig(start, c), samples, o);
    const CalibrationResult& r = fit.result;
    fit.free_parameters = static_cast<int>(r.free.size());
    fit.residuals = r.num_image_residuals;
    fit.rms_px = r.image_rms;  // where it stopped, also for a fit that did not converge
    fit.usable = r.IsSolutionUsable() && std::isfinite(r.image_rms) && r.num_image_residuals > fit.free_parameters;
    if (!fit.usable) {
      fit.failure = r.status == Status::kMaxIterations    ? "its fit ran out of iterations"
                    : r.status == Status::kUnidentifiable ? "these samples do not determine its parameters"
                    : r.IsSolutionUsable()                ? "no image residuals"
                                                          : std::string("its fit is ") + StatusNames()(r.status);
      out.fits.push_back(std::move(fit));
      continue;
    }
    const double n = r.num_image_residuals;
    fit.bic = n * std::log(std::max(1e-300, r.image_rms * r.image_rms)) + fit.free_parameters * std::log(n);
    for (const char* camera : {"left", "right"})
      for (const std::string& name : model::LensParameterNames(r.rig.layout, camera)) {
        const int i = r.rig.params.Find(name);
        if (!r.rig.params[i].free) continue;
        const double sd = r.std_dev[i];
        if (!(std::abs(r.rig.params[i].value - Neutral(name.substr(name.find('.') + 1))) > 2 * sd))
          fit.undetermined.push_back(name);
      }
    if (folds > 1) {
      ValidationOptions v;
      v.folds = folds;
      const ValidationResult held = CrossValidate(r, samples, o, v);
      fit.held_out_px = held.rms_px;
    }
    out.fits.push_back(std::move(fit));
  }

  for (size_t i = 0; i < out.fits.size(); ++i)
    if (out.fits[i].usable && (out.chosen < 0 || out.fits[i].bic < out.fits[out.chosen].bic))
      out.chosen = static_cast<int>(i);
  if (out.chosen < 0) {
    out.findings.push_back("No candidate model fitted these samples.");
    return out;
  }
  const LensFit& best = out.fits[out.chosen];
  for (LensFit& f : out.fits)
    if (f.usable) f.delta_bic = f.bic - best.bic;
  {
    std::ostringstream s;
    s << "The data supports " << best.candidate.label << ": the least BIC";
    if (std::isfinite(best.held_out_px)) s << ", held-out " << Px(best.held_out_px);
    s << ", fit RMS " << Px(best.rms_px) << ".";
    out.findings.push_back(s.str());
  }
  // Held out worse than the chosen by more than sampling explains (an RMS
  // of N residuals scatters by about 1/√(2N) of itself): too simple when
  // its fit is worse too, else it fits its samples but not the others
  // (its coefficients follow the noise).
  const double scatter = 3 / std::sqrt(2.0 * std::max(1, best.residuals));
  for (const LensFit& f : out.fits) {
    if (&f == &best) continue;
    const bool fits_worse = f.rms_px > best.rms_px * (1 + scatter);
    if (!f.usable) {
      // A model that cannot follow the samples often creeps towards its
      // best until the iterations run out: still far off, it is too simple.
      if (std::isfinite(f.rms_px) && f.rms_px > 2 * best.rms_px)
        out.findings.push_back(f.candidate.label + " is too simple for these samples: " + f.failure + " at " +
                               Px(f.rms_px) + " against " + Px(best.rms_px) + ".");
      else
        out.findings.push_back(f.candidate.label + ": " + f.failure + ".");
      continue;
    }
    if (fits_worse && !std::isfinite(f.held_out_px)) {  // its folds did not fit either
      out.findings.push_back(f.candidate.label + " is too simple for these samples: fit " + Px(f.rms_px) +
                             " against " + Px(best.rms_px) + ".");
      continue;
    }
    if (!std::isfinite(f.held_out_px) || !std::isfinite(best.held_out_px) ||
        !(f.held_out_px > best.held_out_px * (1 + scatter)))
      continue;
    if (fits_worse)
      out.findings.push_back(f.candidate.label + " is too simple for these samples: fit " + Px(f.rms_px) +
                             ", held-out " + Px(f.held_out_px) + " against " + Px(best.held_out_px) + ".");
    else
      out.findings.push_back(f.candidate.label + " fits these samples (" + Px(f.rms_px) +
                             ") but does not predict held-out ones: " + Px(f.held_out_px) + " against " +
                             Px(best.held_out_px) + "; its coefficients follow the noise.");
  }
  // A coefficient that adds nothing: a candidate extending another of its
  // model whose held-out error does not improve on it.
  for (const LensFit& with : out.fits)
    for (const LensFit& without : out.fits) {
      if (!with.usable || !without.usable || !Extends(with.candidate, without.candidate)) continue;
      if (!std::isfinite(with.held_out_px) || !std::isfinite(without.held_out_px)) continue;
      if (with.held_out_px < without.held_out_px * (1 - 1 / std::sqrt(2.0 * std::max(1, with.residuals)))) continue;
      std::string added;
      for (const std::string& k : with.candidate.free)
        if (std::find(without.candidate.free.begin(), without.candidate.free.end(), k) ==
            without.candidate.free.end())
          added += (added.empty() ? "" : " ") + k;
      const bool several = added.find(' ') != std::string::npos;
      out.findings.push_back(added + (several ? " add" : " adds") + " nothing: held-out " + Px(without.held_out_px) + " → " +
                             Px(with.held_out_px) + " (" + without.candidate.label + " → " + with.candidate.label +
                             ").");
    }
  if (!best.undetermined.empty()) {
    std::string names;
    for (const std::string& n : best.undetermined) names += (names.empty() ? "" : ", ") + n;
    out.findings.push_back("Of " + best.candidate.label + "'s coefficients, " + names +
                           (best.undetermined.size() == 1 ? " is" : " are each") +
                           " within 2 std of 0: the samples determine " +
                           (best.undetermined.size() == 1 ? "it" : "them") +
                           " only together with the others, or not at all.");
  }
  return out;
}

std::string FormatModelChoice(const ModelChoice& choice) {
  // Columns padded by characters, not bytes (the labels' dashes are UTF-8).
  auto pad = [](const std::string& s, size_t width, bool right = false) {
    const size_t chars = Chars(s);
    const std::string fill(width > chars ? width - chars : 0, ' ');
    return right ? fill + s : s + fill;
  };
  std::ostringstream out;
  size_t width = 20;  // the label column: the widest label and two spaces
  for (const LensFit& f : choice.fits) width = std::max(width, Chars(f.candidate.label) + 2);
  out << pad("lens model", width) << pad("free", 6, true) << pad("fit RMS", 12, true) << pad("held-out", 12, true)
      << pad("ΔBIC", 10, true) << "\n";
  for (size_t i = 0; i < choice.fits.size(); ++i) {
    const LensFit& f = choice.fits[i];
    out << pad(f.candidate.label, width) << pad(std::to_string(f.free_parameters), 6, true);
    if (!f.usable) {
      out << "   did not fit: " << f.failure << "\n";
      continue;
    }
    out << pad(Px(f.rms_px), 12, true) << pad(Px(f.held_out_px), 12, true) << pad(std::to_string(std::lround(f.delta_bic)), 10, true)
        << (static_cast<int>(i) == choice.chosen ? "   ← chosen" : "") << "\n";
  }
  for (const std::string& s : choice.findings) out << s << "\n";
  return out.str();
}

}  // namespace autocal::solver
