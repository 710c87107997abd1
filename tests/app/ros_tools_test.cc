// The exports checked by the ROS tools themselves (issue 34): a real
// roscore and robot_state_publisher, inside a private network namespace
// (unshare -n, only loopback; tests/ros/with_roscore.sh), fed the exported
// URDF and the robot's joint states, publish the camera and tip frames that
// autocal's own model predicts.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include <Eigen/Geometry>

#include "app/export.h"
#include "model/camera_pose.h"
#include "model/loop.h"
#include "tests/common/sample_config.h"

namespace autocal::app {
namespace {

namespace fs = std::filesystem;

// The command's standard output, and its exit status.
std::pair<std::string, int> Capture(const std::string& command) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (!p) return {"", -1};
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = ::pclose(p);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

TEST(RosTools, RobotStatePublisherOnTheExportedUrdfPutsTheTipAndCamerasWhereTheModelDoes) {
  const config::Experiment e = testing::LoadSample("stereo_arm6.yaml");
  model::Rig rig = e.simulation()->truth;
  // The robot's own names for two joints (rig.arm[j].joint), as its /joint_states gives them.
  rig.layout.joint_names.assign(rig.layout.NumReadings(), "");
  rig.layout.joint_names[0] = "waist";
  rig.layout.joint_names[rig.layout.NumJoints() + 1] = "head_left_pan";
  const Eigen::Vector2d head(-0.1, -0.12);
  const fs::path dir = fs::temp_directory_path() / ("autocal_ros_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<std::string> written;
  std::string error;
  ASSERT_TRUE(WriteExports(rig, (dir / "export").string(), "arm6", &head, &written, &error)) << error;

  Eigen::VectorXd q(rig.layout.NumReadings());
  q << 0.3, -1.2, 1.0, -0.5, 0.7, 0.2, head[0], head[1];
  std::ostringstream names, positions;
  positions.precision(17);
  const std::vector<std::string> joint{"waist", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6", "cam_right",
                                       "head_left_pan"};
  for (int i = 0; i < q.size(); ++i) names << (i ? "," : "") << joint[i], positions << (i ? "," : "") << q[i];
  const std::string ros = std::string(AUTOCAL_SOURCE_DIR) + "/tests/ros/";
  const auto [out, status] =
      Capture("unshare -n " + ros + "with_roscore.sh " + dir.string() + " " + ros + "urdf_frames.sh " +
              (dir / "export" / "arm6.urdf").string() + " " + names.str() + " " + positions.str() +
              " arm_tip,left_optical,right_optical 2>&1");
  ASSERT_EQ(status, 0) << out << "\n(needs roscore, ros-robot-state-publisher and python3-tf2-ros: ./dev.sh test "
                                 "installs them; and unshare -n)";

  std::map<std::string, Eigen::Isometry3d> published;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream in(line);
    std::string frame;
    double x, y, z, qx, qy, qz, qw;
    if (!(in >> frame >> x >> y >> z >> qx >> qy >> qz >> qw)) continue;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    t.translation() = Eigen::Vector3d(x, y, z);
    published[frame] = t;
  }
  ASSERT_EQ(published.size(), 3u) << out;
  const model::LoopModel loop(rig.layout);
  const Eigen::VectorXd v = rig.params.Values();
  const Eigen::Vector3d tip = loop.Predict(v.data(), q).tip_in_base;
  EXPECT_LT((published["arm_tip"].translation() - tip).norm(), 1e-9) << "m";
  const std::map<std::string, Eigen::Isometry3d> optical{
      {"left_optical", loop.BaseFromLeft(v.data(), q.data()) * model::CvFromAutocal().inverse()},
      {"right_optical", loop.BaseFromRight(v.data(), q.data()) * model::CvFromAutocal().inverse()}};
  for (const auto& [frame, want] : optical) {
    EXPECT_LT((published[frame].translation() - want.translation()).norm(), 1e-9) << frame << " (m)";
    EXPECT_LT((published[frame].linear() - want.linear()).norm(), 1e-9) << frame;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace autocal::app
