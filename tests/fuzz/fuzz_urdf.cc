// libFuzzer target: `autocal import urdf` (robot/urdf.h). Whatever the XML,
// the import ends (a cycle once walked for ever) with a sentence naming the
// file, or with an arm of finite values whose D-H/Hayati chain puts the
// tracked point where the URDF's own transforms do.
#include <cmath>

#include "model/loop.h"
#include "robot/urdf.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace autocal;
  const std::string path = fuzz::AsFile(data, size, "robot.urdf");
  for (const auto& [base, tip] : {std::pair<const char*, const char*>{"base", "tip"}, {"base_link", "ee_link"}}) {
    robot::UrdfChain chain;
    std::string error;
    if (!robot::ReadUrdfChain(path, base, tip, Eigen::Vector3d(0.02, 0.1, 0), &chain, &error)) {
      AUTOCAL_FUZZ_ASSERT(error.rfind(path, 0) == 0, error);
      continue;
    }
    const robot::ImportedArm arm = robot::ImportArm(chain);
    const model::Rig rig = arm.ToRig();
    const Eigen::VectorXd values = rig.params.Values();
    AUTOCAL_FUZZ_ASSERT(values.allFinite(), "imported values");
    const Eigen::VectorXd readings = Eigen::VectorXd::Zero(rig.layout.NumReadings());
    const Eigen::Vector3d urdf_tip = robot::ComposeTip(chain, readings.head(chain.NumMoving()));
    const Eigen::Vector3d modelled = model::LoopModel(rig.layout).Tip(values.data(), readings.data());
    // ToRig rounds every value to 1e-12; a chain's tip moves by no more than
    // its lengths times that, for each link.
    double reach = 1;
    for (const robot::UrdfJoint& j : chain.path) reach += j.parent_from_joint.translation().norm();
    AUTOCAL_FUZZ_ASSERT((modelled - urdf_tip).norm() <= 1e-9 * reach * (1 + chain.path.size()), "tip");
  }
  return 0;
}
