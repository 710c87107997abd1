#include "plan/options.h"

namespace autocal::plan {

const Names<Criterion>& CriterionNames() {
  static const Names<Criterion> names{{Criterion::kD, "d"},
                                      {Criterion::kAIntrinsics, "a_intrinsics"},
                                      {Criterion::kATip, "a_tip"},
                                      {Criterion::kNoiseAmplification, "nai"}};
  return names;
}

bool Options::IsValid(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (count < 1 || count > kMaxCount) return fail("count must lie in 1 … 100000");
  if (candidates < 1 || candidates > kMaxCandidates) return fail("candidates must lie in 1 … 2000000");
  if (candidates < count) return fail("candidates must be at least count");
  if (!(margin >= 0)) return fail("margin must be ≥ 0 px");
  if (!(min_tip_px > 0 && min_tip_px < max_tip_px)) return fail("min_tip_px must be positive and below max_tip_px");
  if (head_poses < 1 || head_poses > 10000) return fail("head_poses must lie in 1 … 10000");
  if (min_run < 1 || max_run < min_run) return fail("min_run must be at least 1 and max_run at least min_run");
  if (coverage_x < 1 || coverage_y < 1 || coverage_x * coverage_y > 10000)
    return fail("coverage_x and coverage_y must be at least 1 (and their product at most 10000)");
  if (!(coverage_share >= 1)) return fail("coverage_share must be at least 1");
  if (exchange_passes < 0 || exchange_passes > 100) return fail("exchange_passes must lie in 0 … 100");
  if (num_threads < 1 || num_threads > 256) return fail("num_threads must lie in 1 … 256");
  if (!(body.link_radius > 0 && body.pointer_radius > 0 && body.tip_radius > 0))
    return fail("the body's radii must be positive");
  return true;
}

// The keys keep the names configs have always used; docs/PLAN.md describes
// each (a test checks that it names them all).

const OptionTable<Options>& PlanOptionTable() {
  using O = Options;
  static const OptionTable<O> table =
      OptionTable<O>()
          .Int("count", [](O& o) -> auto& { return o.count; }, 1, kMaxCount, "configurations to choose")
          .Choice("criterion", [](O& o) -> auto& { return o.criterion; },
                  CriterionNames(),
                  "what the design optimises (docs/PLAN.md)")
          .Int("candidates", [](O& o) -> auto& { return o.candidates; }, 1, kMaxCandidates,
               "visible candidate configurations to choose from")
          .Int("seed", [](O& o) -> auto& { return o.seed; }, 0, 2147483647, "same seed, same plan")
          .Num("margin", [](O& o) -> auto& { return o.margin; }, "px the tip stays inside both images")
          .Num("min_tip_px", [](O& o) -> auto& { return o.min_tip_px; }, "px: the tip's apparent radius, at least")
          .Num("max_tip_px", [](O& o) -> auto& { return o.max_tip_px; }, "px: the tip's apparent radius, at most")
          .Int("head_poses", [](O& o) -> auto& { return o.head_poses; }, 1, 10000,
               "distinct head poses among the candidates")
          .Int("min_run", [](O& o) -> auto& { return o.min_run; }, 1, 100000,
               "configurations per still head, at least")
          .Int("max_run", [](O& o) -> auto& { return o.max_run; }, 1, 100000,
               "configurations per still head, at most")
          .Int("coverage_x", [](O& o) -> auto& { return o.coverage_x; }, 1, 100, "image coverage grid, columns")
          .Int("coverage_y", [](O& o) -> auto& { return o.coverage_y; }, 1, 100, "image coverage grid, rows")
          .Num("coverage_share", [](O& o) -> auto& { return o.coverage_share; },
               "a cell takes at most this times its even share")
          .Int("exchange_passes", [](O& o) -> auto& { return o.exchange_passes; }, 0, 100,
               "exchange passes after the greedy design")
          .Int("num_threads", [](O& o) -> auto& { return o.num_threads; }, 1, 256, "threads")
          .Num("link_radius", [](O& o) -> auto& { return o.body.link_radius; }, "m, for the occlusion test")
          .Num("pointer_radius", [](O& o) -> auto& { return o.body.pointer_radius; }, "m")
          .Num("tip_radius", [](O& o) -> auto& { return o.body.tip_radius; }, "m");
  return table;
}

}  // namespace autocal::plan
