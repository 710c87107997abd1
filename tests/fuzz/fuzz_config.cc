// libFuzzer target: the config loader (config/experiment.h). Every input
// either loads or is refused with a message naming the file; what loads is
// written back and must load again to the same text (the round trip of
// issue 10, finding 6), or for fixed cameras to the same values.
#include <algorithm>
#include <cmath>

#include "config/experiment.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace autocal;
  const std::string path = fuzz::AsFile(data, size, "config.yaml");
  config::Experiment e;
  config::InputError error;
  if (!config::LoadExperiment(path, &e, &error)) {
    AUTOCAL_FUZZ_ASSERT(error.file == path && !error.message.empty(), error.Format());
    return 0;
  }
  const std::string folder = std::filesystem::path(path).parent_path().string();
  const std::string text = config::ExperimentYaml(e, folder);
  const std::string again = fuzz::AsFile(reinterpret_cast<const uint8_t*>(text.data()), text.size(), "again.yaml");
  config::Experiment back;
  AUTOCAL_FUZZ_ASSERT(config::LoadExperiment(again, &back, &error), error.Format() + "\n" + text);
  // Fixed cameras are written as OpenCV extrinsics, which map onto the head
  // parameters to rounding, not bit for bit: there the values must agree to
  // 1e-12 (relative); everywhere else the text itself comes back.
  if (!e.rig.layout.fixed_cameras) {
    AUTOCAL_FUZZ_ASSERT(config::ExperimentYaml(back, folder) == text, text);
  } else {
    AUTOCAL_FUZZ_ASSERT(back.rig.params.size() == e.rig.params.size(), text);
    for (int i = 0; i < e.rig.params.size(); ++i) {
      const double a = e.rig.params[i].value, b = back.rig.params[i].value;
      AUTOCAL_FUZZ_ASSERT(std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(a)), e.rig.params[i].name + "\n" + text);
      AUTOCAL_FUZZ_ASSERT(e.rig.params[i].free == back.rig.params[i].free, e.rig.params[i].name + "\n" + text);
    }
  }
  return 0;
}
