// libFuzzer target: the result reader (config/result.h), which `predict`,
// `export` and `live --watch` load. What loads is a rig with finite values
// and positive focal lengths, and writes back to the same rig.
#include <cmath>

#include "config/result.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace autocal;
  const std::string path = fuzz::AsFile(data, size, "result.yaml");
  model::Rig rig;
  config::InputError error;
  if (!config::LoadResultRig(path, &rig, &error)) {
    AUTOCAL_FUZZ_ASSERT(error.file == path && !error.message.empty(), error.Format());
    return 0;
  }
  AUTOCAL_FUZZ_ASSERT(rig.params.Values().allFinite(), "values");
  solver::CalibrationResult r;
  r.rig = rig;
  r.std_dev.setConstant(rig.params.size(), NAN);
  std::string werr;
  const std::string copy = path + ".copy";
  AUTOCAL_FUZZ_ASSERT(config::WriteResult(copy, r, {"fuzz", "m", nullptr}, &werr), werr);
  model::Rig back;
  AUTOCAL_FUZZ_ASSERT(config::LoadResultRig(copy, &back, &error), error.Format());
  AUTOCAL_FUZZ_ASSERT(back.params.size() == rig.params.size(), "size");
  for (int i = 0; i < rig.params.size(); ++i)
    AUTOCAL_FUZZ_ASSERT(back.params[i].value == rig.params[i].value && back.params[i].free == rig.params[i].free,
                        rig.params[i].name);
  return 0;
}
