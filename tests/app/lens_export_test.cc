// The wide lenses' exports read back by OpenCV: the fisheye's by
// cv::fisheye::projectPoints, the rational's by cv::projectPoints with its
// eight coefficients, each reprojecting what the model predicts to 1e-9 px;
// their camera_info's distortion_model; a fisheye pair rectified with
// cv::fisheye::stereoRectify, so that a tip lands on one row in both.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include "app/export.h"
#include "config/experiment.h"
#include "model/loop.h"

namespace autocal::app {
namespace {

namespace fs = std::filesystem;

// The truth of samples/fisheye_head.yaml with a point for a tip (OpenCV
// projects points), its cameras of `model` with `lens` for their
// coefficients after f aspect u_off v_off.
model::Rig WideRig(model::CameraModel m, const std::vector<double>& lens) {
  config::Experiment e;
  config::InputError error;
  EXPECT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/fisheye_head.yaml", &e, &error))
      << error.message;
  model::RigLayout layout = e.simulation()->truth.layout;
  layout.tip_radius = 0;
  layout.left.model = layout.right.model = m;
  model::Rig rig = model::WithLayout(e.simulation()->truth, layout);
  for (const char* camera : {"left", "right"}) {
    const int first = rig.params.CameraIndex(camera, model::kF);
    for (size_t i = 0; i < lens.size(); ++i) rig.params[first + model::kK1 + i].value = lens[i];
  }
  return rig;
}

class LensExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("autocal_lens_export_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Tips the rig sees in both cameras at the head's readings.
  std::vector<Eigen::VectorXd> Seen(const model::Rig& rig, const Eigen::Vector2d& head, int count) {
    const model::LoopModel loop(rig.layout);
    const Eigen::VectorXd v = rig.params.Values();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> joint(-1.5, 1.5);
    std::vector<Eigen::VectorXd> out;
    for (int k = 0; k < 20000 && static_cast<int>(out.size()) < count; ++k) {
      Eigen::VectorXd q = Eigen::VectorXd::Zero(rig.layout.NumReadings());
      for (int j = 0; j < rig.layout.NumJoints(); ++j) q[j] = joint(rng);
      q[rig.layout.NumJoints()] = head[0], q[rig.layout.NumJoints() + 1] = head[1];
      const model::Prediction p = loop.Predict(v.data(), q);
      if (p.in_front_left && p.in_front_right && rig.layout.left.InImage(p.uv_left.x(), p.uv_left.y()) &&
          rig.layout.right.InImage(p.uv_right.x(), p.uv_right.y()))
        out.push_back(q);
    }
    return out;
  }

  // Each camera's export read with cv::FileStorage and projected by OpenCV's
  // function for the model, against the model's own prediction; the worst
  // difference (px) and how far off the axis (deg) the widest tip was.
  double WorstReprojection(const model::Rig& rig, const Eigen::Vector2d& head, double* widest) {
    std::vector<std::string> written;
    std::string error;
    EXPECT_TRUE(WriteExports(rig, (dir_ / "export").string(), "wide", &head, &written, &error)) << error;
    const model::LoopModel loop(rig.layout);
    const Eigen::VectorXd v = rig.params.Values();
    const std::vector<Eigen::VectorXd> seen = Seen(rig, head, 200);
    EXPECT_GE(seen.size(), 150u);
    cv::FileStorage poses((dir_ / "export/camera_poses.yaml").string(), cv::FileStorage::READ);
    double worst = 0;
    *widest = 0;
    for (const std::string camera : {"left", "right"}) {
      cv::FileStorage file((dir_ / "export" / (camera + "_camera.yaml")).string(), cv::FileStorage::READ);
      cv::Mat K, D, rvec, tvec;
      file["camera_matrix"] >> K;
      file["distortion_coefficients"] >> D;
      poses[camera + "_rvec"] >> rvec;
      poses[camera + "_tvec"] >> tvec;
      EXPECT_EQ(static_cast<std::string>(file["camera_model"]),
                model::CameraModelNames()(rig.layout.CameraOf(camera).model));
      std::vector<cv::Point3d> tips;
      std::vector<Eigen::Vector2d> want;
      for (const Eigen::VectorXd& q : seen) {
        const model::Prediction p = loop.Predict(v.data(), q);
        tips.emplace_back(p.tip_in_base.x(), p.tip_in_base.y(), p.tip_in_base.z());
        const Eigen::Vector3d& c = camera == "left" ? p.tip_in_left : p.tip_in_right;
        *widest = std::max(*widest, std::atan2(std::hypot(c.x(), c.y()), -c.z()) * 180 / M_PI);
        want.push_back(camera == "left" ? p.uv_left : p.uv_right);
      }
      std::vector<cv::Point2d> uv;
      if (rig.layout.CameraOf(camera).model == model::CameraModel::kEquidistant) {
        EXPECT_EQ(D.total(), 4u);
        cv::fisheye::projectPoints(tips, uv, rvec, tvec, K, D);
      } else {
        cv::projectPoints(tips, rvec, tvec, K, D, uv);
      }
      for (size_t i = 0; i < uv.size(); ++i)
        worst = std::max(worst, (Eigen::Vector2d(uv[i].x, uv[i].y) - want[i]).norm());
    }
    return worst;
  }

  fs::path dir_;
};

TEST_F(LensExportTest, CvFisheyeReadsTheFisheyeExport) {
  const model::Rig rig = WideRig(model::CameraModel::kEquidistant, {0.0155, -0.0054, 0.0007, -0.0002});
  double widest = 0;
  const double worst = WorstReprojection(rig, {0.05, -0.1}, &widest);
  std::printf("equidistant: max |cv::fisheye::projectPoints − model| = %.3g px, tips out to %.1f° off the axis\n",
              worst, widest);
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(widest, 60);  // cv::fisheye is exercised well off the axis
  const YAML::Node info = YAML::LoadFile((dir_ / "export/left_mono_camera_info.yaml").string());
  EXPECT_EQ(info["distortion_model"].as<std::string>(), "equidistant");
  EXPECT_EQ(info["distortion_coefficients"]["cols"].as<int>(), 4);
}

TEST_F(LensExportTest, CvProjectPointsReadsTheRationalExport) {
  // A wide rational lens on the same 800×800 sensor: within its field,
  // OpenCV's rational polynomial with all eight coefficients.
  model::Rig rig = WideRig(model::CameraModel::kRationalOpenCv,
                           {-0.05, 0.01, 0.0003, -0.0002, 0.001, 0.2, 0.02, 0.003});
  for (const char* camera : {"left", "right"}) rig.params[rig.params.CameraIndex(camera, model::kF)].value = 420;
  double widest = 0;
  const double worst = WorstReprojection(rig, {0.05, -0.1}, &widest);
  std::printf("rational: max |cv::projectPoints − model| = %.3g px, tips out to %.1f° off the axis\n", worst, widest);
  EXPECT_LT(worst, 1e-9);
  const YAML::Node info = YAML::LoadFile((dir_ / "export/left_mono_camera_info.yaml").string());
  EXPECT_EQ(info["distortion_model"].as<std::string>(), "rational_polynomial");
  EXPECT_EQ(info["distortion_coefficients"]["cols"].as<int>(), 8);
}

TEST_F(LensExportTest, AFisheyePairIsRectifiedByCvFisheye) {
  const model::Rig rig = WideRig(model::CameraModel::kEquidistant, {0.0155, -0.0054, 0.0007, -0.0002});
  const Eigen::Vector2d head(0.0, 0.0);
  std::vector<std::string> written;
  std::string error;
  ASSERT_TRUE(WriteExports(rig, (dir_ / "export").string(), "wide", &head, &written, &error)) << error;
  auto read = [&](const std::string& camera, cv::Mat* K, cv::Mat* D, cv::Mat* R, cv::Mat* P) {
    const YAML::Node n = YAML::LoadFile((dir_ / "export" / (camera + "_camera_info.yaml")).string());
    EXPECT_EQ(n["distortion_model"].as<std::string>(), "equidistant");
    auto matrix = [&](const char* key, cv::Mat* m) {
      const std::vector<double> data = n[key]["data"].as<std::vector<double>>();
      *m = cv::Mat(n[key]["rows"].as<int>(), n[key]["cols"].as<int>(), CV_64F, const_cast<double*>(data.data()))
               .clone();
    };
    matrix("camera_matrix", K), matrix("distortion_coefficients", D), matrix("rectification_matrix", R);
    matrix("projection_matrix", P);
  };
  cv::Mat Kl, Dl, Rl, Pl, Kr, Dr, Rr, Pr;
  read("left", &Kl, &Dl, &Rl, &Pl);
  read("right", &Kr, &Dr, &Rr, &Pr);
  EXPECT_GT(cv::norm(Rl - cv::Mat::eye(3, 3, CV_64F)), 1e-6) << "the stereo files are rectified";
  const model::LoopModel loop(rig.layout);
  const Eigen::VectorXd v = rig.params.Values();
  double worst = 0;
  int used = 0;
  for (const Eigen::VectorXd& q : Seen(rig, head, 200)) {
    const model::Prediction p = loop.Predict(v.data(), q);
    // Within 60° of both axes, where a rectified pinhole view still holds the point.
    auto off_axis = [](const Eigen::Vector3d& c) { return std::atan2(std::hypot(c.x(), c.y()), -c.z()); };
    if (off_axis(p.tip_in_left) > M_PI / 3 || off_axis(p.tip_in_right) > M_PI / 3) continue;
    std::vector<cv::Point2d> l{{p.uv_left.x(), p.uv_left.y()}}, r{{p.uv_right.x(), p.uv_right.y()}}, lr, rr;
    cv::fisheye::undistortPoints(l, lr, Kl, Dl, Rl, Pl);
    cv::fisheye::undistortPoints(r, rr, Kr, Dr, Rr, Pr);
    worst = std::max(worst, std::abs(lr[0].y - rr[0].y));
    ++used;
  }
  std::printf("fisheye pair: rows differ by at most %.3g px over %d tips\n", worst, used);
  EXPECT_GT(used, 50);
  EXPECT_LT(worst, 1e-4);
}

TEST_F(LensExportTest, TheDoubleSphereSaysWhatOpenCvAndRosLack) {
  const model::Rig rig = WideRig(model::CameraModel::kDoubleSphere, {-0.2, 0.6});
  const Eigen::Vector2d head(0.0, 0.0);
  std::vector<std::string> written;
  std::string error;
  ASSERT_TRUE(WriteExports(rig, (dir_ / "export").string(), "wide", &head, &written, &error)) << error;
  cv::FileStorage file((dir_ / "export/left_camera.yaml").string(), cv::FileStorage::READ);
  EXPECT_EQ(static_cast<std::string>(file["camera_model"]), "double_sphere");
  EXPECT_DOUBLE_EQ(static_cast<double>(file["xi"]), -0.2);
  EXPECT_TRUE(file["distortion_coefficients"].empty());
  EXPECT_FALSE(fs::exists(dir_ / "export/left_mono_camera_info.yaml"));
}

}  // namespace
}  // namespace autocal::app
