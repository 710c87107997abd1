#include "solver/options.h"

namespace autocal::solver {

const Names<LossKind>& LossKindNames() {
  static const Names<LossKind> names{{LossKind::kNone, "none"}, {LossKind::kHuber, "huber"}, {LossKind::kCauchy, "cauchy"}};
  return names;
}

const Names<CalibrationOptions::Initialize>& InitializeNames() {
  using I = CalibrationOptions::Initialize;
  static const Names<I> names{{I::kAuto, "auto"}, {I::kAutoFocal, "auto_focal"}, {I::kNone, "none"}};
  return names;
}

// The keys keep the names configs have always used; docs/CONFIG.md describes
// each (a test checks that it names them all).

const OptionTable<CalibrationOptions>& CalibrationOptionTable() {
  using O = CalibrationOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .Choice("residual", [](O& o) -> auto& { return o.residual; },
                  model::ResidualKindNames(),
                  "image (projected tip minus measured pixels) or task (eq. 13, triangulated minus modelled tip)")
          .Int("max_iterations", [](O& o) -> auto& { return o.solver.max_iterations; }, 1, 1000000,
               "LM steps tried, accepted or not")
          .Num("function_tolerance", [](O& o) -> auto& { return o.solver.function_tolerance; },
               "stop when the relative cost decrease of an accepted step is below this")
          .Num("gradient_tolerance", [](O& o) -> auto& { return o.solver.gradient_tolerance; },
               "stop when the residual is within this angle (rad) of orthogonal to every column")
          .Num("parameter_tolerance", [](O& o) -> auto& { return o.solver.parameter_tolerance; },
               "stop when the step is below this relative to the parameters")
          .Num("initial_damping", [](O& o) -> auto& { return o.solver.initial_damping; },
               "λ at the first step, relative to diag(JᵀJ)")
          .Num("collapse_ratio", [](O& o) -> auto& { return o.collapse_ratio; },
               "task-space collapse guard: stop when the free lengths shrink below this fraction")
          .Int("num_threads", [](O& o) -> auto& { return o.solver.num_threads; }, 1, 256,
               "threads for the normal equations")
          .Choice("loss", [](O& o) -> auto& { return o.solver.loss.kind; },
                  LossKindNames(),
                  "robust loss per camera observation")
          .Num("loss_scale", [](O& o) -> auto& { return o.solver.loss.scale; }, "the loss's scale, residual units")
          .Flag("reject_outliers", [](O& o) -> auto& { return o.reject_outliers; },
                "iterative MAD rejection of samples")
          .Num("outlier_threshold", [](O& o) -> auto& { return o.outlier_threshold; },
               "rejection threshold in robust standard deviations")
          .Int("max_rejection_rounds", [](O& o) -> auto& { return o.max_rejection_rounds; }, 1, 1000,
               "rounds of rejection at most")
          .Num("correlation_threshold", [](O& o) -> auto& { return o.correlation_threshold; },
               "|ρ| above this is reported")
          .Num("weak_tip_ratio", [](O& o) -> auto& { return o.weak_tip_ratio; },
               "the tip's worst-known direction is named, with its remedy, when the calibration knows it this many "
               "times worse than one stereo view of it")
          .Choice("initialize", [](O& o) -> auto& { return o.initialize; },
                  InitializeNames(),
                  "the start: camera poses (and focal lengths) found from the data, or the nominal rig as it is");
  return table;
}

const OptionTable<IdentifiabilityOptions>& IdentifiabilityOptionTable() {
  using O = IdentifiabilityOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .Num("null_threshold", [](O& o) -> auto& { return o.null_threshold; },
               "relative singular value of a null direction")
          .Num("weak_threshold", [](O& o) -> auto& { return o.weak_threshold; },
               "relative singular value of a weak direction")
          .Num("member_threshold", [](O& o) -> auto& { return o.member_threshold; },
               "|component| of a direction for a parameter to be named in it")
          .Flag("models", [](O& o) -> auto& { return o.models; },
                "run also compares the lens models on the samples (check --models)");
  return table;
}

const OptionTable<ValidationOptions>& ValidationOptionTable() {
  using O = ValidationOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .Int("folds", [](O& o) -> auto& { return o.folds; }, 0, 1000, "k of k-fold; 0 turns validation off")
          .Int("seed", [](O& o) -> auto& { return o.seed; }, 0, 2147483647, "which configurations go to which fold")
          .Num("generalise_ratio", [](O& o) -> auto& { return o.generalise_ratio; },
               "held-out RMS over the fit's image-space σ̂ above this: does not generalise")
          .Text("group_by", [](O& o) -> auto& { return o.group_by; },
                "a samples column: leave one group out instead of k-fold, scored per group");
  return table;
}

}  // namespace autocal::solver
