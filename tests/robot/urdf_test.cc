// `autocal import urdf` (robot/urdf.h, model/axes.h): the imported D-H/Hayati
// chain against the URDF's own transforms, composed here straight from
// urdfdom's model, for random readings over each joint's range; and the
// joints autocal refuses, each with its sentence.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include <Eigen/Geometry>
#include <urdf_parser/urdf_parser.h>

#include "config/experiment.h"
#include "model/loop.h"
#include "robot/urdf.h"

namespace autocal::robot {
namespace {

const std::string kUrdfDir = std::string(AUTOCAL_SOURCE_DIR) + "/samples/urdf/";

// The tracked point from the URDF alone: each joint's origin, then its turn.
Eigen::Vector3d UrdfdomTip(const std::string& path, const std::string& base, const std::string& tip,
                           const Eigen::Vector3d& offset, const std::vector<double>& readings) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  std::vector<urdf::JointSharedPtr> up;
  for (urdf::LinkConstSharedPtr l = model->getLink(tip); l->name != base; l = model->getLink(l->parent_joint->parent_link_name))
    up.push_back(l->parent_joint);
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  size_t k = 0;
  for (auto it = up.rbegin(); it != up.rend(); ++it) {
    const urdf::Pose& p = (*it)->parent_to_joint_origin_transform;
    double x, y, z, w;
    p.rotation.getQuaternion(x, y, z, w);
    t = t * Eigen::Translation3d(p.position.x, p.position.y, p.position.z) * Eigen::Quaterniond(w, x, y, z);
    if ((*it)->type != urdf::Joint::FIXED)
      t = t * Eigen::AngleAxisd(readings[k++], Eigen::Vector3d((*it)->axis.x, (*it)->axis.y, (*it)->axis.z).normalized());
  }
  return t * offset;
}

struct Case {
  const char* file;
  const char* base;
  const char* tip;
  Eigen::Vector3d offset;
  int joints;
  int hayati;  // links expected to be Hayati
};

class UrdfImport : public ::testing::TestWithParam<Case> {};

TEST_P(UrdfImport, ImportedChainReproducesTheUrdfToANanometre) {
  const Case& c = GetParam();
  const std::string path = kUrdfDir + c.file;
  UrdfChain chain;
  std::string error;
  ASSERT_TRUE(ReadUrdfChain(path, c.base, c.tip, c.offset, &chain, &error)) << error;
  ASSERT_EQ(chain.NumMoving(), c.joints);
  const ImportedArm arm = ImportArm(chain);
  ASSERT_EQ(static_cast<int>(arm.links.size()), c.joints + 1);

  const model::Rig rig = arm.ToRig();
  const model::RigLayout& layout = rig.layout;
  int hayati = 0;
  for (const model::LinkValues& v : arm.links) hayati += v.convention == model::Convention::kHayati;
  EXPECT_EQ(hayati, c.hayati);
  EXPECT_EQ(arm.links.back().alpha, 0.0);  // the tip's link (docs/ARCHITECTURE.md §3)
  const model::LoopModel loop(layout);
  const Eigen::VectorXd params = rig.params.Values();

  std::mt19937_64 rng(11);
  double worst = 0;
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<double> q(c.joints);
    Eigen::VectorXd readings = Eigen::VectorXd::Zero(c.joints + 2);
    for (int k = 0; k < c.joints; ++k) {
      auto [lo, hi] = chain.path.empty() ? std::pair{-3.0, 3.0} : arm.limits[k];
      if (!std::isfinite(lo)) lo = -3.14159, hi = 3.14159;
      q[k] = readings[k] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    const Eigen::Vector3d want = UrdfdomTip(path, c.base, c.tip, c.offset, q);
    worst = std::max(worst, (loop.Tip(params.data(), readings.data()) - want).norm());
    // The reader's own composition agrees too.
    worst = std::max(worst, (ComposeTip(chain, readings.head(c.joints)) - want).norm());
  }
  EXPECT_LT(worst, 1e-9) << c.file;
}

INSTANTIATE_TEST_SUITE_P(
    ThreeArms, UrdfImport,
    ::testing::Values(
        // 6R industrial, shoulder and elbow offsets, an offset wrist, a tilted
        // mount on a fixed joint: A0 (base z ∥ joint 1) and joint 2 ∥ 3 are Hayati.
        Case{"industrial6.urdf", "world", "flange", {0.03, -0.01, 0.12}, 6, 2},
        // 7 joints, twisted frames, a tilted tool on two fixed joints: only A0.
        Case{"arm7.urdf", "link0", "tool", {0.0, 0.01, 0.04}, 7, 1},
        // UR5: joints 2, 3 and 4 parallel, plus A0.
        Case{"ur5.urdf", "base_link", "ee_link", {0.05, 0.0, 0.02}, 6, 3}),
    [](const ::testing::TestParamInfo<Case>& info) {
      std::string name = info.param.file;
      return name.substr(0, name.find('.'));
    });

TEST(UrdfImport, FreeSetFixesTheBaseAndOneLength) {
  UrdfChain chain;
  std::string error;
  ASSERT_TRUE(ReadUrdfChain(kUrdfDir + "ur5.urdf", "base_link", "ee_link", {0.05, 0, 0.02}, &chain, &error)) << error;
  const ImportedArm arm = ImportArm(chain);
  EXPECT_TRUE(arm.free[0].empty());  // the base link is the URDF's base
  for (const std::string& p : arm.free[1]) EXPECT_TRUE(p != "theta_off" && p != "s") << p;
  ASSERT_GE(arm.unit_link, 1);
  EXPECT_NEAR(std::abs(arm.links[arm.unit_link].a), 0.425, 1e-9);  // the upper arm
  for (const std::string& p : arm.free[arm.unit_link]) EXPECT_NE(p, "a");
  EXPECT_EQ(arm.free.back(), (std::vector<std::string>{"theta_off", "s", "a"}));
  EXPECT_NE(arm.comments[2].find("shoulder_lift_joint"), std::string::npos) << arm.comments[2];
  EXPECT_NE(arm.comments[2].find("Hayati"), std::string::npos) << arm.comments[2];
}

TEST(UrdfImport, TheJointsKeepTheirNamesThroughTheConfig) {
  // The URDF's names are what the robot's /joint_states carry: the rig keeps
  // them (rig.arm[j].joint), and a config writes and reads them back (the
  // exported URDF's use of them: tests/app/export_test.cc).
  UrdfChain chain;
  std::string error;
  ASSERT_TRUE(ReadUrdfChain(kUrdfDir + "ur5.urdf", "base_link", "ee_link", {0.05, 0, 0.02}, &chain, &error)) << error;
  const ImportedArm arm = ImportArm(chain);
  const std::vector<std::string> names{"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                       "wrist_1_joint",      "wrist_2_joint",       "wrist_3_joint"};
  EXPECT_EQ(arm.joint_names, names);
  const model::Rig rig = arm.ToRig();
  const std::string yaml = config::ArmSectionYaml(rig, arm.comments, "");
  EXPECT_NE(yaml.find("joint: shoulder_pan_joint"), std::string::npos) << yaml;
  // A config whose rig names its joints writes and reads them back.
  config::Experiment e;
  config::InputError load_error;
  ASSERT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/default.yaml", &e, &load_error));
  e.rig.layout.joint_names.assign(e.rig.layout.NumReadings(), "");
  for (int j = 0; j < 6; ++j) e.rig.layout.joint_names[j] = names[j];
  const std::string path = (std::filesystem::temp_directory_path() / "autocal_named_joints.yaml").string();
  std::ofstream(path) << config::ExperimentYaml(e, "");
  config::Experiment named;
  ASSERT_TRUE(config::LoadExperiment(path, &named, &load_error)) << load_error.Format();
  for (int j = 0; j < 6; ++j) EXPECT_EQ(named.rig.layout.JointName(j), names[j]) << j;
  EXPECT_EQ(named.rig.layout.JointName(6), "");  // the head's axes keep cam_right, cam_left
  EXPECT_EQ(config::ExperimentYaml(named, ""), config::ExperimentYaml(e, ""));
  std::filesystem::remove(path);
}

std::string WriteUrdf(const std::string& name, const std::string& joints) {
  const std::string path = (std::filesystem::temp_directory_path() / ("autocal_" + name + ".urdf")).string();
  std::ofstream(path) << "<robot name='t'><link name='a'/><link name='b'/><link name='c'/>" << joints << "</robot>";
  return path;
}

TEST(UrdfImport, RefusesWhatItCannotCalibrateWithASentence) {
  const std::string revolute =
      "<joint name='j1' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>";
  struct Bad {
    std::string name, second_joint, want;
  } bad[] = {
      {"prismatic", "<joint name='slide' type='prismatic'><parent link='b'/><child link='c'/><axis xyz='1 0 0'/>"
                    "<limit lower='0' upper='1' effort='1' velocity='1'/></joint>", "'slide' is prismatic"},
      {"mimic", "<joint name='finger' type='revolute'><parent link='b'/><child link='c'/><axis xyz='1 0 0'/>"
                "<limit lower='0' upper='1' effort='1' velocity='1'/><mimic joint='j1'/></joint>", "mimics 'j1'"},
  };
  for (const Bad& b : bad) {
    UrdfChain chain;
    std::string error;
    EXPECT_FALSE(ReadUrdfChain(WriteUrdf(b.name, revolute + b.second_joint), "a", "c", {0, 0, 0}, &chain, &error));
    EXPECT_NE(error.find(b.want), std::string::npos) << error;
  }
  UrdfChain chain;
  std::string error;
  const std::string ok = WriteUrdf("ok", revolute + "<joint name='j2' type='fixed'><parent link='b'/><child link='c'/></joint>");
  EXPECT_FALSE(ReadUrdfChain(ok, "a", "nowhere", {0, 0, 0}, &chain, &error));
  EXPECT_NE(error.find("no link 'nowhere'"), std::string::npos) << error;
  EXPECT_FALSE(ReadUrdfChain(ok, "c", "a", {0, 0, 0}, &chain, &error));
  EXPECT_NE(error.find("does not descend"), std::string::npos) << error;
  EXPECT_FALSE(ReadUrdfChain(WriteUrdf("broken", "<joint name='x' type='revolute'>"), "a", "c", {0, 0, 0}, &chain, &error));
  EXPECT_NE(error.find("is not a URDF"), std::string::npos) << error;
  EXPECT_FALSE(ReadUrdfChain("/nonexistent.urdf", "a", "c", {0, 0, 0}, &chain, &error));
  EXPECT_NE(error.find("no such file"), std::string::npos) << error;
}

}  // namespace
}  // namespace autocal::robot
