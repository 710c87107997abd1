// Which lens model the data chooses (solver/model_choice.h), counted: for
// each lens of tests/common/lens_cases.h, `draws` noise draws of its
// samples (0.3 px), calibrated with the lens's own model and refitted from
// that estimate with every candidate model (as check --models); how often each
// candidate is chosen (least BIC), and, over the first `held_out_draws`
// draws with 5-fold validation, each candidate's median held-out error
// and how often the comparison calls it too simple.
//
// Usage: autocal_bench_model_choice [draws] [held_out_draws] [lens]   (default 40, 5, every lens;
//   lens: a part of its label). A draw that chooses another model prints its table on stderr.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "base/numbers.h"
#include "solver/model_choice.h"
#include "tests/common/lens_cases.h"

int main(int argc, char** argv) {
  using namespace autocal;
  const int draws = argc > 1 ? std::atoi(argv[1]) : 40;
  const int held_out_draws = argc > 2 ? std::atoi(argv[2]) : 5;
  const std::vector<solver::LensCandidate>& candidates = solver::DefaultLensCandidates();
  std::printf("lens model chosen from %d draws of each lens's samples (0.3 px noise), by least BIC\n", draws);
  std::printf("%-20s", "data \\ fitted");
  for (const auto& c : candidates) std::printf(" %18s", c.label.c_str());
  std::printf("   right\n");
  std::vector<std::string> flags;
  const std::string only = argc > 3 ? argv[3] : "";
  for (const testing::LensCase& lens : testing::LensCases()) {
    if (!only.empty() && lens.label.find(only) == std::string::npos) continue;
    std::map<std::string, int> chosen;
    std::map<std::string, std::vector<double>> held_out;
    std::map<std::string, int> too_simple;
    for (int d = 0; d < draws; ++d) {
      const std::vector<model::Sample> samples = testing::LensSamples(lens, 0.3, 100 + d);
      const int folds = d < held_out_draws ? 5 : 0;
      const solver::ModelChoice choice =
          solver::CompareLensModels(testing::LensStart(lens, samples), samples, lens.experiment.calibration, folds);
      if (choice.chosen >= 0) ++chosen[choice.fits[choice.chosen].candidate.label];
      if (choice.chosen < 0 || choice.fits[choice.chosen].candidate.label != lens.label)
        std::fprintf(stderr, "%s data, draw %d: chose %s\n%s", lens.label.c_str(), d,
                     choice.chosen < 0 ? "none" : choice.fits[choice.chosen].candidate.label.c_str(),
                     solver::FormatModelChoice(choice).c_str());
      if (folds == 0) continue;
      for (const solver::LensFit& f : choice.fits) {
        if (f.usable && std::isfinite(f.held_out_px)) held_out[f.candidate.label].push_back(f.held_out_px);
        for (const std::string& s : choice.findings)
          if (s.rfind(f.candidate.label + " is too simple", 0) == 0) ++too_simple[f.candidate.label];
      }
    }
    std::printf("%-20s", lens.label.c_str());
    for (const auto& c : candidates) std::printf(" %18d", chosen[c.label]);
    std::printf("   %d of %d\n", chosen[lens.label], draws);
    std::string line = lens.label + " data, held-out median (too simple in " + std::to_string(held_out_draws) + "):";
    for (const auto& c : candidates) {
      const std::vector<double>& h = held_out[c.label];
      line += "  " + c.label + " " + (h.empty() ? std::string("did not fit") : FormatNumber(Median(h), 3) + " px") +
              " (" + std::to_string(too_simple[c.label]) + ")";
    }
    flags.push_back(line);
  }
  for (const std::string& line : flags) std::printf("%s\n", line.c_str());
  return 0;
}
