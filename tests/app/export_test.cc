// Exports read back by the tools they are for: OpenCV's cv::projectPoints with
// the exported K, dist and pose reproduces `autocal predict`; the URDF joints
// compose to the same forward kinematics as the model.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <tuple>
#include <random>
#include <sstream>
#include <sys/wait.h>

#include <opencv2/calib3d.hpp>
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <tinyxml2.h>
#include <yaml-cpp/yaml.h>

#include "app/export.h"
#include "config/experiment.h"
#include "config/result.h"
#include "config/samples_csv.h"
#include "model/loop.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "tests/common/urdf_frames.h"

namespace autocal::app {
namespace {

namespace fs = std::filesystem;

int Shell(const std::string& cmd) {
  const int status = std::system((cmd + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::vector<double>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  return rows;
}

class ExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("autocal_export_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    config::Experiment e;
    config::InputError error;
    ASSERT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/stereo_arm6.yaml", &e, &error));
    const auto samples = sim::VisibleSamples(
        sim::SimulateSamples(e.simulation()->truth, e.simulation()->configurations, e.simulation()->noise));
    result_ = solver::Calibrate(e.rig, samples, e.calibration);
    ASSERT_TRUE(result_.IsSolutionUsable());
    std::string werr;
    ASSERT_TRUE(config::WriteResult((dir_ / "result.yaml").string(), result_, {"arm6", "m", nullptr}, &werr));
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  solver::CalibrationResult result_;
};

TEST_F(ExportTest, OpenCvProjectPointsReproducesPredict) {
  const double cam_right = -0.12, cam_left = -0.07;
  // Configurations at those head readings, written as a samples CSV.
  const model::Rig& rig = result_.rig;
  const model::LoopModel loop(rig.layout);
  const Eigen::VectorXd v = rig.params.Values();
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<model::Sample> rows;
  while (rows.size() < 50) {
    model::Sample s;
    s.readings.resize(8);
    s.readings << M_PI + 0.6 * U(rng), -M_PI / 2 + 0.8 * U(rng), M_PI / 2 + 0.8 * U(rng), 1.5 * U(rng),
        1.2 * U(rng), M_PI * U(rng), cam_right, cam_left;
    const model::Prediction p = loop.Predict(v.data(), s.readings);
    if (p.in_front_left && p.in_front_right && rig.layout.left.InImage(p.uv_left[0], p.uv_left[1]) &&
        rig.layout.right.InImage(p.uv_right[0], p.uv_right[1]))
      rows.push_back(s);
  }
  std::string werr;
  ASSERT_TRUE(config::WriteSamplesCsv((dir_ / "angles.csv").string(), rig.layout, rows, &werr));
  const std::string bin = AUTOCAL_BINARY;
  ASSERT_EQ(Shell("'" + bin + "' predict '" + (dir_ / "result.yaml").string() + "' --samples '" +
                  (dir_ / "angles.csv").string() + "' --out '" + (dir_ / "predicted.csv").string() + "'"), 0);
  ASSERT_EQ(Shell("'" + bin + "' export '" + (dir_ / "result.yaml").string() + "' --head-angles " +
                  std::to_string(cam_right) + "," + std::to_string(cam_left) + " --out '" +
                  (dir_ / "export").string() + "'"), 0);
  const auto predicted = ReadCsv((dir_ / "predicted.csv").string());
  ASSERT_EQ(predicted.size(), rows.size());

  cv::FileStorage poses((dir_ / "export/camera_poses.yaml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(poses.isOpened());
  for (const std::string camera : {"left", "right"}) {
    cv::FileStorage cam((dir_ / ("export/" + camera + "_camera.yaml")).string(), cv::FileStorage::READ);
    ASSERT_TRUE(cam.isOpened());
    cv::Mat K, dist, rvec, tvec;
    cam["camera_matrix"] >> K;
    cam["distortion_coefficients"] >> dist;
    poses[camera + "_rvec"] >> rvec;
    poses[camera + "_tvec"] >> tvec;
    EXPECT_EQ(static_cast<int>(cam["image_width"]), 640);
    std::vector<cv::Point3d> tips;
    for (const auto& row : predicted) tips.emplace_back(row[12], row[13], row[14]);  // tip_x y z
    std::vector<cv::Point2d> uv;
    cv::projectPoints(tips, rvec, tvec, K, dist, uv);
    const int col = camera == "left" ? 8 : 10;  // u_<camera> in predict's output
    double worst = 0;
    for (size_t i = 0; i < uv.size(); ++i) {
      worst = std::max(worst, std::abs(uv[i].x - predicted[i][col]));
      worst = std::max(worst, std::abs(uv[i].y - predicted[i][col + 1]));
    }
    // 17-digit files and the same formula: agreement to rounding, far below 1e-6 px.
    EXPECT_LT(worst, 1e-6) << camera;
    std::printf("%s camera: max |projectPoints - predict| = %.3g px over %zu points\n", camera.c_str(),
                worst, uv.size());
  }
}

TEST_F(ExportTest, TheStereoCameraInfoRectifiesThePairToOneRowPerPoint) {
  // The ROS stereo pair (as stereo_image_proc reads it): each camera's K, D,
  // R and P. A tip seen by both, its pixels undistorted and rectified with
  // them, lands on one row in both images, and the right P's Tx is −f′·B.
  const Eigen::Vector2d head(-0.1, -0.1);
  std::vector<std::string> written;
  std::string werr;
  ASSERT_TRUE(WriteExports(result_.rig, (dir_ / "export").string(), "arm6", &head, &written, &werr)) << werr;
  StereoRectification want;
  ASSERT_TRUE(RectifyStereo(result_.rig, head, &want, &werr)) << werr;
  struct Info {
    cv::Mat K, D, R, P;
  };
  auto read = [&](const std::string& file) {
    const YAML::Node n = YAML::LoadFile((dir_ / "export" / file).string());
    auto matrix = [&](const char* key) {
      const YAML::Node m = n[key];
      const std::vector<double> data = m["data"].as<std::vector<double>>();
      return cv::Mat(m["rows"].as<int>(), m["cols"].as<int>(), CV_64F, const_cast<double*>(data.data())).clone();
    };
    EXPECT_EQ(n["distortion_model"].as<std::string>(), "plumb_bob");
    return Info{matrix("camera_matrix"), matrix("distortion_coefficients"), matrix("rectification_matrix"),
                matrix("projection_matrix")};
  };
  const Info left = read("left_camera_info.yaml"), right = read("right_camera_info.yaml");
  EXPECT_NEAR(left.P.at<double>(0, 3), 0, 1e-12);
  EXPECT_NEAR(right.P.at<double>(0, 3), -right.P.at<double>(0, 0) * want.baseline, 1e-9 * right.P.at<double>(0, 0));
  EXPECT_GT(want.baseline, 0.01);
  EXPECT_LT(cv::norm(left.R * left.R.t() - cv::Mat::eye(3, 3, CV_64F)), 1e-12);
  // The mono files stay as they were: no rectification.
  EXPECT_EQ(cv::norm(read("left_mono_camera_info.yaml").R - cv::Mat::eye(3, 3, CV_64F)), 0);
  const model::LoopModel loop(result_.rig.layout);
  const Eigen::VectorXd v = result_.rig.params.Values();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> joint(-0.6, 0.6);
  double worst = 0;
  int seen = 0;
  for (int k = 0; k < 200; ++k) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(result_.rig.layout.NumReadings());
    for (int j = 0; j < result_.rig.layout.NumJoints(); ++j) q[j] = joint(rng);
    q[result_.rig.layout.NumJoints()] = head[0], q[result_.rig.layout.NumJoints() + 1] = head[1];
    const model::Prediction p = loop.Predict(v.data(), q);
    if (!p.in_front_left || !p.in_front_right) continue;
    std::vector<cv::Point2d> l{{p.uv_left.x(), p.uv_left.y()}}, r{{p.uv_right.x(), p.uv_right.y()}}, lr, rr;
    const cv::TermCriteria exact(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-14);
    cv::undistortPoints(l, lr, left.K, left.D, left.R, left.P, exact);
    cv::undistortPoints(r, rr, right.K, right.D, right.R, right.P, exact);
    worst = std::max(worst, std::abs(lr[0].y - rr[0].y));
    EXPECT_GT(lr[0].x - rr[0].x, 0) << "a point in front has a positive disparity";
    ++seen;
  }
  EXPECT_GT(seen, 100);
  EXPECT_LT(worst, 1e-6) << "px between the two rectified rows";

  // camera_tf.launch: each optical frame from head_base, the inverse of camera_poses.yaml's camera-from-base.
  tinyxml2::XMLDocument launch;
  ASSERT_EQ(launch.LoadFile((dir_ / "export" / "camera_tf.launch").string().c_str()), tinyxml2::XML_SUCCESS);
  cv::FileStorage poses((dir_ / "export" / "camera_poses.yaml").string(), cv::FileStorage::READ);
  int nodes = 0;
  for (const tinyxml2::XMLElement* node = launch.RootElement()->FirstChildElement("node"); node;
       node = node->NextSiblingElement("node"), ++nodes) {
    std::istringstream args(node->Attribute("args"));
    double x, y, z, qx, qy, qz, qw;
    std::string parent, child;
    args >> x >> y >> z >> qx >> qy >> qz >> qw >> parent >> child;
    EXPECT_EQ(parent, "head_base");
    const std::string cam = child.substr(0, child.find('_'));
    cv::Mat rvec, tvec, R;
    poses[cam + "_rvec"] >> rvec;
    poses[cam + "_tvec"] >> tvec;
    cv::Rodrigues(rvec, R);
    Eigen::Matrix3d cv_R;
    Eigen::Vector3d cv_t;
    cv::cv2eigen(R, cv_R);
    cv::cv2eigen(tvec, cv_t);
    const Eigen::Quaterniond r(qw, qx, qy, qz);
    EXPECT_LT((r.toRotationMatrix() - cv_R.transpose()).norm(), 1e-9) << cam;
    EXPECT_LT((Eigen::Vector3d(x, y, z) + cv_R.transpose() * cv_t).norm(), 1e-9) << cam;
  }
  EXPECT_EQ(nodes, 2);
}

TEST_F(ExportTest, TheUrdfCarriesTheRigsJointLimitsAndHangsOffTheUsersLink) {
  std::vector<std::string> written;
  std::string werr;
  ASSERT_TRUE(WriteExports(result_.rig, (dir_ / "export").string(), "arm6", nullptr, &written, &werr, "world"))
      << werr;
  std::ifstream in(dir_ / "export" / "arm6.urdf");
  const std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // samples/stereo_arm6.yaml's limits: joint 1 the PUMA's ±2.7925 rad, the head's axes [−0.4, 0.2].
  EXPECT_NE(urdf.find("<joint name=\"joint_1\" type=\"revolute\">"), std::string::npos);
  EXPECT_NE(urdf.find("<limit lower=\"-2.7925\" upper=\"2.7925\""), std::string::npos) << urdf;
  EXPECT_NE(urdf.find("<limit lower=\"-0.7854\" upper=\"3.927\""), std::string::npos) << urdf;
  EXPECT_EQ(urdf.find("lower=\"-3.14159"), std::string::npos) << "every joint of this rig has its limits";
  for (const UrdfJoint& j : UrdfJoints(result_.rig))
    if (j.name == "cam_right" || j.name == "cam_left") {
      EXPECT_EQ(j.lower, -0.4) << j.name;
      EXPECT_EQ(j.upper, 0.2) << j.name;
    }
  EXPECT_NE(urdf.find("<link name=\"world\"/>"), std::string::npos);
  EXPECT_NE(urdf.find("<joint name=\"head_base_joint\" type=\"fixed\">\n    <parent link=\"world\"/>\n    "
                      "<child link=\"head_base\"/>"),
            std::string::npos)
      << urdf;
}

TEST_F(ExportTest, TheUrdfNamesItsJointsAsTheRobotDoes) {
  // A rig whose links name their joints (rig.arm[j].joint, what `import
  // urdf` writes): the URDF's joints carry those names, so that
  // robot_state_publisher takes the robot's /joint_states as they are.
  model::Rig rig = result_.rig;
  rig.layout.joint_names.assign(rig.layout.NumReadings(), "");
  rig.layout.joint_names[0] = "waist";
  rig.layout.joint_names[5] = "flange";
  rig.layout.joint_names[rig.layout.NumJoints() + 1] = "head_left_pan";
  std::vector<std::string> names;
  for (const UrdfJoint& j : UrdfJoints(rig))
    if (j.type == "revolute") names.push_back(j.name);
  EXPECT_EQ(names, (std::vector<std::string>{"waist", "joint_2", "joint_3", "joint_4", "joint_5", "flange",
                                             "head_left_pan", "cam_right"}));
}

TEST_F(ExportTest, UrdfJointsComposeToTheModelsKinematics) {
  // The calibrated rig with a second marker (rig.points), to see its joint too.
  model::RigLayout layout = result_.rig.layout;
  layout.points = {"led1"};
  model::Rig rig = model::WithLayout(result_.rig, layout);
  rig.params[rig.params.Find("point.1.theta_off")].value = 2.1;
  rig.params[rig.params.Find("point.1.s")].value = 0.04;
  rig.params[rig.params.Find("point.1.a")].value = 0.07;
  const model::LoopModel loop(rig.layout);
  const Eigen::VectorXd v = rig.params.Values();
  const std::vector<UrdfJoint> joints = UrdfJoints(rig);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> U(-M_PI, M_PI);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(8);
    for (int k = 0; k < 8; ++k) q[k] = U(rng);
    std::map<std::string, Eigen::Isometry3d> base_from = testing::UrdfFrames(joints, q);
    ASSERT_TRUE(base_from.count("arm_tip"));
    EXPECT_LT((base_from["arm_tip"].matrix() - loop.BaseFromTip(v.data(), q.data()).matrix()).norm(), 1e-9);
    ASSERT_TRUE(base_from.count("point_led1"));
    EXPECT_LT((base_from["point_led1"].matrix() - loop.BaseFromTip(v.data(), q.data(), 1).matrix()).norm(), 1e-9);
    EXPECT_LT((base_from["left_camera"].matrix() - loop.BaseFromLeft(v.data(), q.data()).matrix()).norm(), 1e-9);
    EXPECT_LT((base_from["right_camera"].matrix() - loop.BaseFromRight(v.data(), q.data()).matrix()).norm(), 1e-9);
  }
}

// Fixed cameras: rvec/tvec in a config → autocal's head parameters → the
// config written back, the result and `export`'s camera_poses.yaml all give
// the same rvec/tvec, and cv::projectPoints with them reproduces the model.
TEST(ExportFixedCameras, ImportExportRoundTripsTheOpenCvExtrinsics) {
  const fs::path dir = fs::temp_directory_path() / ("autocal_fixed_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ifstream in(std::string(AUTOCAL_SOURCE_DIR) + "/samples/fixed_cameras.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  // Replace the nominal look_at poses by OpenCV extrinsics.
  const cv::Vec3d rvec_left(1.1, -1.2, 1.3), tvec_left(-0.1, 0.45, 1.6);
  const cv::Vec3d rvec_right(1.3, -1.1, 1.2), tvec_right(0.2, 0.4, 1.7);
  auto form = [](const cv::Vec3d& r, const cv::Vec3d& t) {
    std::ostringstream o;
    o << std::setprecision(17) << "pose: {rvec: [" << r[0] << ", " << r[1] << ", " << r[2] << "], tvec: [" << t[0]
      << ", " << t[1] << ", " << t[2] << "]}";
    return o.str();
  };
  for (const auto& [from, to] : {std::pair{std::string("pose: {position: [1.6, 0.3, 0.8], look_at: [0.35, 0.0, 0.3]}"),
                                           form(rvec_left, tvec_left)},
                                 std::pair{std::string("pose: {position: [1.6, -0.3, 0.8], look_at: [0.35, 0.0, 0.3]}"),
                                           form(rvec_right, tvec_right)}}) {
    const size_t at = yaml.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    yaml.replace(at, from.size(), to);
  }
  const std::string config = (dir / "fixed.yaml").string();
  std::ofstream(config) << yaml;
  config::Experiment e;
  config::InputError error;
  ASSERT_TRUE(config::LoadExperiment(config, &e, &error)) << error.Format();
  ASSERT_TRUE(e.rig.layout.fixed_cameras);

  // The config written back loads to the same rig.
  const std::string again = (dir / "again.yaml").string();
  std::ofstream(again) << config::ExperimentYaml(e, dir.string());
  config::Experiment e2;
  ASSERT_TRUE(config::LoadExperiment(again, &e2, &error)) << error.Format();
  ASSERT_TRUE(e2.rig.layout.fixed_cameras);
  for (int i = 0; i < e.rig.params.size(); ++i) {
    EXPECT_NEAR(e2.rig.params[i].value, e.rig.params[i].value, 1e-9) << e.rig.params[i].name;
    EXPECT_EQ(e2.rig.params[i].free, e.rig.params[i].free) << e.rig.params[i].name;
  }

  // export → camera_poses.yaml, through the result format.
  solver::CalibrationResult r;
  r.rig = e.rig;
  const std::string result = (dir / "result.yaml").string();
  std::string werr;
  ASSERT_TRUE(config::WriteResult(result, r, {}, &werr)) << werr;
  model::Rig loaded;
  ASSERT_TRUE(config::LoadResultRig(result, &loaded, &error)) << error.Format();
  ASSERT_TRUE(loaded.layout.fixed_cameras);
  std::vector<std::string> written;
  ASSERT_TRUE(WriteExports(loaded, (dir / "export").string(), "fixed", nullptr, &written, &werr)) << werr;
  cv::FileStorage poses((dir / "export" / "camera_poses.yaml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(poses.isOpened());
  for (const auto& [cam, rvec, tvec] : {std::tuple{std::string("left"), rvec_left, tvec_left},
                                        std::tuple{std::string("right"), rvec_right, tvec_right}}) {
    cv::Mat r_out, t_out;
    poses[cam + "_rvec"] >> r_out;
    poses[cam + "_tvec"] >> t_out;
    EXPECT_LT(cv::norm(r_out - cv::Mat(rvec)), 1e-9) << cam;
    EXPECT_LT(cv::norm(t_out - cv::Mat(tvec)), 1e-9) << cam;
    // OpenCV projects a base point where the model does.
    const model::LoopModel loop(loaded.layout);
    const Eigen::VectorXd v = loaded.params.Values();
    Eigen::VectorXd q = Eigen::VectorXd::Zero(loaded.layout.NumReadings());
    q << 0.3, -1.2, 1.0, -0.5, 0.7, 0.2, 0, 0;
    const model::Prediction p = loop.Predict(v.data(), q);
    const Eigen::Vector3d tip = p.tip_in_base;
    cv::Mat K, dist;
    cv::eigen2cv(model::Camera::CameraMatrix(model::CameraIntrinsics(loaded, cam).data()), K);
    cv::eigen2cv(Eigen::Matrix<double, 1, 5>(model::Camera::OpenCvDistortion(model::CameraIntrinsics(loaded, cam).data()).transpose()), dist);
    std::vector<cv::Point2d> uv;
    cv::projectPoints(std::vector<cv::Point3d>{{tip.x(), tip.y(), tip.z()}}, r_out, t_out, K, dist, uv);
    const Eigen::Vector2d want = cam == "left" ? p.uv_left : p.uv_right;
    EXPECT_NEAR(uv[0].x, want.x(), 1e-6) << cam;
    EXPECT_NEAR(uv[0].y, want.y(), 1e-6) << cam;
  }
  fs::remove_all(dir);
}

TEST(ExportRpy, RoundTripsIncludingGimbalLock) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> U(-M_PI, M_PI);
  for (int k = 0; k < 200; ++k) {
    const double pitch = k % 10 == 0 ? M_PI / 2 : U(rng) / 2;
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(U(rng), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(U(rng), Eigen::Vector3d::UnitX())).toRotationMatrix();
    const Eigen::Vector3d rpy = RollPitchYaw(r);
    const Eigen::Matrix3d back = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX())).toRotationMatrix();
    EXPECT_LT((back - r).norm(), 1e-9);
  }
}

}  // namespace
}  // namespace autocal::app
