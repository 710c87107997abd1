// The exports checked by the ROS tools themselves (docs/FORMATS.md, "Exports"), each beside a
// real roscore inside a private network namespace (unshare -n, only
// loopback; tests/ros/with_roscore.sh): robot_state_publisher, fed the
// exported URDF and the robot's joint states, publishes the camera and tip
// frames that autocal's own model predicts; stereo_image_proc, fed the
// exported camera_info pair, rectifies the tip onto one row in both images.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <filesystem>
#include <map>
#include <sstream>

#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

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

TEST(RosTools, StereoImageProcRectifiesWithTheExportedCameraInfoSoTheTipSharesARowAndItsPointIsTheTip) {
  // The exported pair's camera_info into stereo_image_proc, with frames of
  // the tip: a small bright blob drawn where the model projects it (its
  // distortion included). In the rectified images stereo_image_proc
  // publishes, the tip lies on the same row in both, and its point cloud
  // puts the tip where it is.
  const config::Experiment e = testing::LoadSample("default.yaml");
  const model::Rig& rig = e.simulation()->truth;
  const Eigen::Vector2d head(-0.1, -0.12);
  const fs::path dir = fs::temp_directory_path() / ("autocal_rectify_" + std::to_string(::getpid()));
  fs::create_directories(dir / "frames");
  std::vector<std::string> written;
  std::string error;
  ASSERT_TRUE(WriteExports(rig, (dir / "export").string(), "arm6", &head, &written, &error)) << error;
  const model::LoopModel loop(rig.layout);
  const Eigen::VectorXd v = rig.params.Values();
  const int w = rig.layout.left.width, h = rig.layout.left.height;
  std::ofstream list(dir / "frames" / "frames.txt");
  std::vector<Eigen::Vector4d> drawn;  // u, v left and right
  std::vector<Eigen::Vector3d> tips;   // in the left optical frame (OpenCV's axes)
  Eigen::VectorXd q(rig.layout.NumReadings());
  for (int k = 0; k < 60 && drawn.size() < 24; ++k) {
    q << 0.3 - 0.05 * k, -1.0 + 0.03 * k, 0.9, -0.5 + 0.04 * k, 0.7, 0.2, head[0], head[1];
    const model::Prediction p = loop.Predict(v.data(), q);
    const bool inside = p.in_front_left && p.in_front_right && p.uv_left.minCoeff() > 20 && p.uv_right.minCoeff() > 20 &&
                        p.uv_left.x() < w - 20 && p.uv_right.x() < w - 20 && p.uv_left.y() < h - 20 &&
                        p.uv_right.y() < h - 20;
    if (!inside) continue;
    const int index = static_cast<int>(drawn.size());
    for (const auto& [side, uv] : {std::pair{std::string("left"), p.uv_left}, {std::string("right"), p.uv_right}}) {
      std::vector<uint8_t> image(static_cast<size_t>(w) * h, 10);
      for (int y = static_cast<int>(uv.y()) - 8; y <= static_cast<int>(uv.y()) + 8; ++y)
        for (int x = static_cast<int>(uv.x()) - 8; x <= static_cast<int>(uv.x()) + 8; ++x) {
          const double r2 = (x - uv.x()) * (x - uv.x()) + (y - uv.y()) * (y - uv.y());
          image[static_cast<size_t>(y) * w + x] = static_cast<uint8_t>(std::lround(10 + 240 * std::exp(-r2 / (2 * 2.0 * 2.0))));
        }
      std::ofstream(dir / "frames" / (side + "_" + std::to_string(index) + ".gray"), std::ios::binary)
          .write(reinterpret_cast<const char*>(image.data()), static_cast<std::streamsize>(image.size()));
    }
    list << index << " " << w << " " << h << "\n";
    drawn.push_back({p.uv_left.x(), p.uv_left.y(), p.uv_right.x(), p.uv_right.y()});
    tips.push_back(model::CvFromAutocal() * p.tip_in_left);
  }
  list.close();
  ASSERT_GE(drawn.size(), 8u);
  const std::string ros = std::string(AUTOCAL_SOURCE_DIR) + "/tests/ros/";
  const auto [out, status] = Capture("unshare -n " + ros + "with_roscore.sh " + dir.string() + " " + ros +
                                     "rectify.sh " + (dir / "frames").string() + " " +
                                     (dir / "export" / "left_camera_info.yaml").string() + " " +
                                     (dir / "export" / "right_camera_info.yaml").string() + " 2>&1");
  ASSERT_EQ(status, 0) << out << "\n(needs roscore and ros-stereo-image-proc: ./dev.sh test installs them)";
  // points2 is in the left rectified frame: the optical frame turned by the camera_info's R.
  const YAML::Node left = YAML::LoadFile((dir / "export" / "left_camera_info.yaml").string());
  const YAML::Node right = YAML::LoadFile((dir / "export" / "right_camera_info.yaml").string());
  Eigen::Matrix3d rectify;
  for (int i = 0; i < 9; ++i) rectify(i / 3, i % 3) = left["rectification_matrix"]["data"][i].as<double>();
  auto p = [](const YAML::Node& n, int i) { return n["projection_matrix"]["data"][i].as<double>(); };
  // The tip triangulated from its rectified centroids with the pair's P (ROS's stereo model: the right P's Tx = −f′·B).
  auto triangulated = [&](double lx, double ly, double rx) {
    const double z = -p(right, 3) / (lx - rx - (p(left, 2) - p(right, 2)));
    return Eigen::Vector3d((lx - p(left, 2)) * z / p(left, 0), (ly - p(left, 6)) * z / p(left, 5), z);
  };
  std::vector<double> row_gap, point_error, triangulation_error;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream in(line);
    int index;
    double lx, ly, rx, ry;
    std::string x, y, z;  // "nan" where block matching found no disparity
    if (!(in >> index >> lx >> ly >> rx >> ry >> x >> y >> z)) continue;
    row_gap.push_back(std::abs(ly - ry));
    EXPECT_GT(lx - rx, 0) << "frame " << index << ": a tip in front has a positive disparity";
    const Eigen::Vector3d point(std::stod(x), std::stod(y), std::stod(z));
    point_error.push_back(point.allFinite() ? (point - rectify * tips[index]).norm() : INFINITY);
    triangulation_error.push_back((triangulated(lx, ly, rx) - rectify * tips[index]).norm());
  }
  ASSERT_GE(row_gap.size(), drawn.size() - 2) << out;  // a pair may be dropped by the node's queue at start
  std::sort(row_gap.begin(), row_gap.end());
  const double median = row_gap[row_gap.size() / 2];
  std::cout << "stereo_image_proc: the tip's rows apart by " << median << " px (median), " << row_gap.back()
            << " px (worst) over " << row_gap.size() << " rectified pairs\n";
  EXPECT_LE(median, 0.1);
  // The tip triangulated from its centroids in the rectified pair with the
  // pair's P matrices: where the model puts it.
  std::sort(triangulation_error.begin(), triangulation_error.end());
  const double triangulation_median = triangulation_error[triangulation_error.size() / 2];
  // And stereo_image_proc's own points2 (its block matching, then the same
  // P). OpenCV's block matcher gives disparity in 1/16 px, and at this rig's
  // range (1.55–1.69 m, f′·B ≈ 150 px·m) a step is 1.1 mm of depth, so this
  // is its quantisation and sub-pixel bias more than the camera_info
  // (rectify.sh sets its prefilter cap so the bright tip is not clipped).
  std::sort(point_error.begin(), point_error.end());
  const double point_median = point_error[point_error.size() / 2];
  std::cout << "stereo_image_proc: the tip triangulated from its rectified rows " << triangulation_median * 1000
            << " mm (median) from the truth; points2 puts it " << point_median * 1000 << " mm (median), "
            << point_error.back() * 1000 << " mm (worst) from the truth, at " << tips[0].norm() << " m\n";
  EXPECT_LE(triangulation_median, 0.2e-3) << out;
  EXPECT_LE(point_median, 1e-3) << out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace autocal::app
