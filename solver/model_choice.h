// The data choosing the lens model: the same samples fitted with each
// candidate model of the cameras (model/camera.h), compared by held-out
// error (k-fold, solver/validation.h) and by the Bayesian information
// criterion of the image residuals, N·ln(RSS/N) + n·ln(N) for N residuals
// and n free parameters. The model of least BIC is chosen; a model whose
// held-out error exceeds the chosen one's by more than the noise explains
// is too simple (or, fitting as well, follows the noise); coefficients a
// model gains nothing with on held-out data add nothing; the chosen model's
// coefficients within two std of 0 are named.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "model/rig.h"
#include "solver/calibration.h"
#include "solver/options.h"
#include "solver/validation.h"

namespace autocal::solver {

// A model for both cameras and the lens coefficients it frees (names within
// the model: "k1", "xi"); the rest of the rig's free set stays as it is.
struct LensCandidate {
  std::string label;  // "pinhole k1 k2", "equidistant k1–k4", …
  model::CameraModel model = model::CameraModel::kPinholeOpenCv;
  std::vector<std::string> free;
};

// pinhole k1 k2; pinhole k1 k2 k3; rational k1–k6; equidistant k1–k4;
// double sphere ξ α.
const std::vector<LensCandidate>& DefaultLensCandidates();

// The candidates for a rig: its own lens first ("rational k1 k2 k4
// as configured": both cameras' model and the lens coefficients they free),
// unless one of the defaults is that already or its cameras differ, then
// the defaults.
std::vector<LensCandidate> LensCandidatesFor(const model::Rig& rig);

struct LensFit {
  LensCandidate candidate;
  bool usable = false;
  std::string failure;          // why not, in a few words
  int free_parameters = 0;
  int residuals = 0;
  double rms_px = NAN;          // the fit's image RMS
  double held_out_px = NAN;     // its k-fold held-out RMS (NaN without validation)
  double bic = NAN;
  double delta_bic = NAN;       // over the chosen model's
  std::vector<std::string> undetermined;  // its free lens coefficients within 2 std of neutral (0; α ½)
  CalibrationResult result;
};

struct ModelChoice {
  std::vector<LensFit> fits;  // in the candidates' order
  int chosen = -1;            // index into fits; −1 when none fitted
  // What the comparison says, a sentence each: which model the data
  // supports, which are too simple, which coefficients add nothing.
  std::vector<std::string> findings;
};

// The rig `start` (its own free set, its cameras' f aspect u_off v_off)
// refitted with each candidate's lens, on the same samples: a coefficient
// the start's lens has with the same meaning from its value, the others
// from neutral (0; the double sphere at ξ 0, α ½, which images near the
// axis as the pinhole does), with three times options' iterations. `folds` > 1: held-out errors by
// k-fold validation; 0: the criterion only. `progress`, when given, is
// called before each fit with its label.
ModelChoice CompareLensModels(const model::Rig& start, const std::vector<model::Sample>& samples,
                              const CalibrationOptions& options, int folds,
                              const std::vector<LensCandidate>& candidates = DefaultLensCandidates(),
                              const std::function<void(const std::string&)>& progress = {});

// The comparison as a table and its findings, for a person.
std::string FormatModelChoice(const ModelChoice& choice);

}  // namespace autocal::solver
