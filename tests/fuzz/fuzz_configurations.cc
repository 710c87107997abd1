// libFuzzer target: a configurations CSV (what `autocal plan` writes, what
// data.simulate.configurations and `simulate --configurations` read): the
// samples reader's readings-only form, for a six-joint rig with two-dimensional
// cameras. Whatever reads is finite and writes back to the same readings; a
// plan's expected image columns are never taken for measurements.
#include <cmath>

#include "config/samples_csv.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace autocal;
  const std::string path = fuzz::AsFile(data, size, "configurations.csv");
  model::RigLayout layout;
  layout.arm.assign(7, model::Convention::kDH);
  std::vector<model::Sample> rows;
  config::InputError error;
  if (!config::ReadSamplesCsv(path, layout, &rows, &error, /*readings_only=*/true)) {
    AUTOCAL_FUZZ_ASSERT(error.file == path && !error.message.empty(), error.Format());
    return 0;
  }
  AUTOCAL_FUZZ_ASSERT(!rows.empty(), "no configurations without an error");
  for (const model::Sample& s : rows)
    AUTOCAL_FUZZ_ASSERT(s.readings.size() == layout.NumReadings() && s.readings.allFinite(), "readings");
  std::string werr;
  const std::string copy = path + ".copy";
  AUTOCAL_FUZZ_ASSERT(config::WriteSamplesCsv(copy, layout, rows, &werr, {}, "a plan", /*readings_only=*/true), werr);
  std::vector<model::Sample> back;
  AUTOCAL_FUZZ_ASSERT(config::ReadSamplesCsv(copy, layout, &back, &error, true), error.Format());
  AUTOCAL_FUZZ_ASSERT(back.size() == rows.size(), "row count");
  for (size_t i = 0; i < back.size(); ++i) AUTOCAL_FUZZ_ASSERT(back[i].readings == rows[i].readings, "readings back");
  // Read as samples, a file with a plan's expected coordinates and no
  // measured ones is refused as a plan.
  std::vector<model::Sample> measured;
  const bool as_samples = config::ReadSamplesCsv(path, layout, &measured, &error);
  if (!as_samples && error.message.rfind("this is a plan", 0) == 0) return 0;
  if (as_samples)
    for (const model::Sample& s : measured)
      AUTOCAL_FUZZ_ASSERT(std::isfinite(s.u_left) && std::isfinite(s.v_right), "measured coordinates");
  return 0;
}
