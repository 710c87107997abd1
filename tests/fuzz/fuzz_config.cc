// libFuzzer target: the config loader (config/experiment.h). Every input
// either loads or is refused with a message naming the file; what loads is
// written back and must load again to the same text (the round trip), or for fixed cameras to the same rig.
#include "config/experiment.h"
#include "tests/common/same_rig.h"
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
  // Fixed cameras are written as OpenCV extrinsics: their poses come back to
  // rounding, not bit for bit (tests/common/same_rig.h); everywhere else the
  // text itself comes back.
  if (!e.rig.layout.fixed_cameras)
    AUTOCAL_FUZZ_ASSERT(config::ExperimentYaml(back, folder) == text, text);
  const std::string difference = testing::RigDifference(e.rig, back.rig);
  AUTOCAL_FUZZ_ASSERT(difference.empty(), difference + "\n" + text);
  AUTOCAL_FUZZ_ASSERT(!e.simulation() == !back.simulation(), text);
  if (e.simulation()) {
    const std::string truth = testing::RigDifference(e.simulation()->truth, back.simulation()->truth);
    AUTOCAL_FUZZ_ASSERT(truth.empty(), "truth: " + truth + "\n" + text);
  }
  return 0;
}
