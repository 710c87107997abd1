// libFuzzer target: the samples CSV reader (config/samples_csv.h), for a
// two-joint rig with one-dimensional cameras, a six-joint rig with
// two-dimensional ones, and the readings-only form `predict` uses. Whatever
// reads must hold finite numbers and write back to the same samples.
#include <cmath>

#include "config/samples_csv.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

autocal::model::RigLayout Layout(int joints, int dimensions) {
  autocal::model::RigLayout layout;
  layout.arm.assign(joints + 1, autocal::model::Convention::kDH);
  layout.left.dimensions = layout.right.dimensions = dimensions;
  return layout;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace autocal;
  const std::string path = fuzz::AsFile(data, size, "samples.csv");
  for (const model::RigLayout& layout : {Layout(2, 1), Layout(6, 2)})
    for (bool readings_only : {false, true}) {
      std::vector<model::Sample> samples;
      config::InputError error;
      if (!config::ReadSamplesCsv(path, layout, &samples, &error, readings_only)) {
        AUTOCAL_FUZZ_ASSERT(error.file == path && !error.message.empty(), error.Format());
        continue;
      }
      AUTOCAL_FUZZ_ASSERT(!samples.empty(), "no samples without an error");
      for (const model::Sample& s : samples) {
        AUTOCAL_FUZZ_ASSERT(s.readings.size() == layout.NumReadings() && s.readings.allFinite(), "readings");
        AUTOCAL_FUZZ_ASSERT(std::isfinite(s.u_left) && std::isfinite(s.v_left) && std::isfinite(s.u_right) &&
                                std::isfinite(s.v_right),
                            "image coordinates");
      }
      if (readings_only) continue;
      std::string werr;
      const std::string copy = path + ".copy";
      AUTOCAL_FUZZ_ASSERT(config::WriteSamplesCsv(copy, layout, samples, &werr), werr);
      std::vector<model::Sample> back;
      AUTOCAL_FUZZ_ASSERT(config::ReadSamplesCsv(copy, layout, &back, &error), error.Format());
      AUTOCAL_FUZZ_ASSERT(back.size() == samples.size(), "row count");
      for (size_t i = 0; i < back.size(); ++i)
        AUTOCAL_FUZZ_ASSERT(back[i].readings == samples[i].readings && back[i].u_left == samples[i].u_left &&
                                back[i].u_right == samples[i].u_right,
                            "values");
    }
  return 0;
}
