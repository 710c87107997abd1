#include "app/export.h"

#include "base/numbers.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <yaml-cpp/yaml.h>

#include "config/error.h"
#include "model/camera_pose.h"
#include "model/chain.h"
#include "model/loop.h"

namespace autocal::app {

namespace fs = std::filesystem;

namespace {

double Value(const model::Rig& rig, const std::string& name) {
  const int i = rig.params.Find(name);
  return i < 0 ? 0.0 : rig.params[i].value;
}

// The constant part of a link: everything after its Rot(z, reading), i.e.
// Rot(z, θ_off) Trans(z,s) Trans(x,a) Rot(x,α) (D-H) or … Rot(y,β) (Hayati).
Eigen::Isometry3d LinkConstant(const model::Rig& rig, const std::string& chain, int j,
                               model::Convention c) {
  const std::string p = chain + "." + std::to_string(j) + ".";
  Eigen::Isometry3d t;
  t.matrix() = model::LinkMatrix(c, Value(rig, p + "theta_off"), Value(rig, p + "s"),
                                 Value(rig, p + "a"), Value(rig, p + "alpha"), Value(rig, p + "beta"));
  return t;
}

UrdfJoint Joint(const std::string& name, const std::string& parent, const std::string& child,
                const std::string& type, const Eigen::Isometry3d& origin, Eigen::Vector3d axis,
                int reading) {
  return {name, parent, child, type, origin.translation(), RollPitchYaw(origin.linear()), axis, reading};
}

bool WriteText(const fs::path& path, const std::string& text, std::vector<std::string>* written,
               std::string* error) {
  if (!config::WriteFileAtomically(path.string(), text, error)) return false;
  if (written) written->push_back(path.string());
  return true;
}

void EmitMatrix(YAML::Emitter& out, const char* key, const Eigen::MatrixXd& m) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rows" << YAML::Value << static_cast<int>(m.rows());
  out << YAML::Key << "cols" << YAML::Value << static_cast<int>(m.cols());
  std::vector<double> data;
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) data.push_back(m(r, c));
  out << YAML::Key << "data" << YAML::Value << YAML::Flow << data;
  out << YAML::EndMap;
}

// A camera's K and its distortion vector (1 × N) as its model's OpenCV
// function takes them (cv::projectPoints, cv::fisheye); dist is empty for
// the double sphere, which OpenCV lacks.
void OpenCvCamera(const model::Rig& rig, const std::string& camera, cv::Mat* K, cv::Mat* dist) {
  const Eigen::VectorXd k = model::CameraIntrinsics(rig, camera);
  cv::eigen2cv(model::Camera::CameraMatrix(k.data()), *K);
  const std::vector<double> d = model::OpenCvDistortion(rig.layout.CameraOf(camera).model, k.data());
  *dist = d.empty() ? cv::Mat() : cv::Mat(d, true).reshape(1, 1);
}

// A ROS camera_info: mono (R = I, P = [K 0]) without `rectified`, else the
// pair's rectification R and projection P (StereoRectification).
std::string RosCameraInfo(const model::Rig& rig, const std::string& camera, const std::string& name,
                          const StereoRectification* rectified = nullptr) {
  const model::CameraLayout& cl = rig.layout.CameraOf(camera);
  const Eigen::VectorXd k = model::CameraIntrinsics(rig, camera);
  const Eigen::Matrix3d K = model::Camera::CameraMatrix(k.data());
  const std::vector<double> dist = model::OpenCvDistortion(cl.model, k.data());
  Eigen::Matrix<double, 3, 4> P = Eigen::Matrix<double, 3, 4>::Zero();
  P.leftCols<3>() = K;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (rectified) {
    R = camera == "left" ? rectified->R_left : rectified->R_right;
    P = camera == "left" ? rectified->P_left : rectified->P_right;
  }
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "image_width" << YAML::Value << cl.width;
  out << YAML::Key << "image_height" << YAML::Value << cl.height;
  out << YAML::Key << "camera_name" << YAML::Value << name + "_" + camera;
  EmitMatrix(out, "camera_matrix", K);
  out << YAML::Key << "distortion_model" << YAML::Value << model::RosDistortionModel(cl.model);
  EmitMatrix(out, "distortion_coefficients", Eigen::Map<const Eigen::RowVectorXd>(dist.data(), dist.size()));
  EmitMatrix(out, "rectification_matrix", R);
  EmitMatrix(out, "projection_matrix", P);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

// Each camera's frame from the base (autocal's axes), the head at its two angles.
std::array<Eigen::Isometry3d, 2> BaseFromCameras(const model::Rig& rig, const Eigen::Vector2d& head_angles) {
  const model::LoopModel loop(rig.layout);
  const Eigen::VectorXd v = rig.params.Values();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(rig.layout.NumReadings());
  q[rig.layout.NumJoints()] = head_angles[0];
  q[rig.layout.NumJoints() + 1] = head_angles[1];
  return {loop.BaseFromLeft(v.data(), q.data()), loop.BaseFromRight(v.data(), q.data())};
}

// A ROS 1 launch file of two tf2_ros static_transform_publisher nodes: each
// camera's optical frame (z forward, y down) from `frame` (head_base, or the
// link given with --parent, which head_base coincides with) at the head's angles.
std::string StaticTfLaunch(const model::Rig& rig, const Eigen::Vector2d& head_angles, const std::string& frame) {
  const std::array<Eigen::Isometry3d, 2> base_from = BaseFromCameras(rig, head_angles);
  std::ostringstream out;
  out << "<launch>\n  <!-- autocal: the cameras' optical frames (OpenCV/ROS: z forward, y down) from " << frame
      << ",\n       with cam_right " << FormatNumber(head_angles[0], 12) << " rad and cam_left "
      << FormatNumber(head_angles[1], 12) << " rad. Arguments: x y z qx qy qz qw parent child. -->\n";
  for (const std::string camera : {"left", "right"}) {
    const Eigen::Isometry3d base_from_optical = base_from[camera == "left" ? 0 : 1] * model::CvFromAutocal().inverse();
    const Eigen::Quaterniond r(base_from_optical.linear());
    const Eigen::Vector3d t = base_from_optical.translation();
    out << "  <node pkg=\"tf2_ros\" type=\"static_transform_publisher\" name=\"" << camera
        << "_optical_tf\" args=\"" << FormatNumber(t.x(), 12) << " " << FormatNumber(t.y(), 12) << " "
        << FormatNumber(t.z(), 12) << " " << FormatNumber(r.x(), 12) << " " << FormatNumber(r.y(), 12) << " "
        << FormatNumber(r.z(), 12) << " " << FormatNumber(r.w(), 12) << " " << frame << " " << camera
        << "_optical\"/>\n";
  }
  out << "</launch>\n";
  return out.str();
}

// The links of the arms (chain "arm": every arm's, one after the other) or
// of the head, one row each.
std::string LinkTable(const model::Rig& rig, const std::string& chain) {
  std::ostringstream out;
  out << "link,convention,theta_off,s,a,alpha,beta,free\n";
  std::vector<std::pair<std::string, model::Convention>> links;  // prefix, convention
  if (chain == "arm") {
    for (int a = 0; a < rig.layout.NumArms(); ++a)
      for (int j = 0; j <= rig.layout.ArmJoints(a); ++j)
        links.emplace_back(rig.layout.ArmPrefix(a) + "." + std::to_string(j), rig.layout.ArmLinks(a)[j]);
  } else {
    for (int j = 0; j < 4; ++j) links.emplace_back(chain + "." + std::to_string(j), rig.layout.head[j]);
  }
  for (const auto& [link, c] : links) {
    const std::string p = link + ".";
    std::string free;
    for (const std::string& n : model::LinkParameterNames(c)) {
      const int i = rig.params.Find(p + n);
      if (rig.params[i].free) free += (free.empty() ? "" : " ") + n;
    }
    out << link << "," << model::ConventionNames()(c) << "," << FormatNumber(Value(rig, p + "theta_off"), 12)
        << "," << (c == model::Convention::kDH ? FormatNumber(Value(rig, p + "s"), 12) : "") << ","
        << FormatNumber(Value(rig, p + "a"), 12) << "," << FormatNumber(Value(rig, p + "alpha"), 12) << ","
        << (c == model::Convention::kHayati ? FormatNumber(Value(rig, p + "beta"), 12) : "") << "," << free << "\n";
  }
  return out.str();
}

std::string Urdf(const model::Rig& rig, const std::string& name, const std::string& parent) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n"
      << "<!-- autocal: the calibrated arm and stereo head of '" << name << "' as a URDF fragment.\n"
      << "     Frames: head_base is autocal's base (the left camera's rotation axis);\n"
      << "     *_camera frames look along -z (the paper's), *_optical frames are OpenCV/ROS\n"
      << "     (z forward, y down). Joint offsets are applied in the origins, so joint\n"
      << "     positions are the raw readings. Lengths in the config's unit. -->\n"
      << "<robot name=\"" << name << "\">\n";
  std::vector<std::string> links{"head_base"};
  std::vector<UrdfJoint> joints = UrdfJoints(rig);
  if (!parent.empty()) {
    links.insert(links.begin(), parent);
    joints.insert(joints.begin(), Joint("head_base_joint", parent, "head_base", "fixed", Eigen::Isometry3d::Identity(),
                                        Eigen::Vector3d::UnitZ(), -1));
  }
  for (const UrdfJoint& j : joints) links.push_back(j.child);
  for (const std::string& l : links) out << "  <link name=\"" << l << "\"/>\n";
  for (const UrdfJoint& j : joints) {
    out << "  <joint name=\"" << j.name << "\" type=\"" << j.type << "\">\n"
        << "    <parent link=\"" << j.parent << "\"/>\n    <child link=\"" << j.child << "\"/>\n"
        << "    <origin xyz=\"" << FormatNumber(j.xyz.x(), 12) << " " << FormatNumber(j.xyz.y(), 12) << " " << FormatNumber(j.xyz.z(), 12)
        << "\" rpy=\"" << FormatNumber(j.rpy.x(), 12) << " " << FormatNumber(j.rpy.y(), 12) << " " << FormatNumber(j.rpy.z(), 12) << "\"/>\n";
    if (j.type == "revolute")
      out << "    <axis xyz=\"" << FormatNumber(j.axis.x(), 12) << " " << FormatNumber(j.axis.y(), 12) << " " << FormatNumber(j.axis.z(), 12)
          << "\"/>\n    <limit lower=\"" << FormatNumber(j.lower, 12) << "\" upper=\"" << FormatNumber(j.upper, 12)
          << "\" effort=\"0\" velocity=\"0\"/>\n";
    out << "  </joint>\n";
  }
  out << "</robot>\n";
  return out.str();
}

}  // namespace

Eigen::Vector3d RollPitchYaw(const Eigen::Matrix3d& r) {
  const double pitch = std::atan2(-r(2, 0), std::hypot(r(0, 0), r(1, 0)));
  if (std::hypot(r(0, 0), r(1, 0)) < 1e-12) {  // gimbal lock: put it all in roll
    return {std::atan2(-r(1, 2), r(1, 1)), pitch, 0.0};
  }
  return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
}

std::vector<UrdfJoint> UrdfJoints(const model::Rig& rig) {
  // T = A0·Rz(q1)·B1·Rz(q2)·B2 … with B_j the constant part of link j: each
  // joint's origin is the previous link's constant part, its axis z.
  std::vector<UrdfJoint> joints;
  const model::RigLayout& layout = rig.layout;
  const int n = layout.NumJoints();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  // Each arm's chain from the base: joint_j, arm_link_j, arm_tip for one
  // arm; <name>_joint_j, <name>_link_j, <name>_tip for each of rig.arms.
  for (int a = 0; a < layout.NumArms(); ++a) {
    const std::string name = layout.ArmName(a), chain = layout.ArmPrefix(a);
    const std::string joint = name.empty() ? "joint_" : name + "_joint_", link = name.empty() ? "arm_link_" : name + "_link_";
    const std::string tip = name.empty() ? "arm_tip" : name + "_tip";
    const int na = layout.ArmJoints(a);
    std::string parent = "head_base";
    for (int j = 1; j <= na; ++j) {
      const std::string child = link + std::to_string(j);
      const std::string own = layout.ArmJointName(a, j - 1);  // the robot's name, as /joint_states gives it
      joints.push_back(Joint(own.empty() ? joint + std::to_string(j) : own, parent, child, "revolute",
                             LinkConstant(rig, chain, j - 1, layout.ArmLinks(a)[j - 1]), z, j - 1));
      const auto [lower, upper] = layout.ArmLimit(a, j - 1);
      if (std::isfinite(lower) && std::isfinite(upper)) joints.back().lower = lower, joints.back().upper = upper;
      parent = child;
    }
    joints.push_back(Joint(tip + "_joint", parent, tip, "fixed", LinkConstant(rig, chain, na, layout.ArmLinks(a)[na]), z, -1));
    // The arm's other markers (rig.points), each on its own last link after joint N.
    for (int k = 1; k < layout.NumPoints(); ++k) {
      if (layout.TargetArm(k) != a) continue;
      const std::string point = layout.points[k - 1];
      joints.push_back(Joint("point_" + point + "_joint", parent, "point_" + point, "fixed",
                             LinkConstant(rig, "point", k, model::Convention::kDH), z, -1));
    }
  }
  // Left camera: base →Rz(θ_L)·B̃2·Ã3→ camera.
  // Fixed cameras have no axes: their "pan" joints are fixed at reading 0.
  const std::string pan = rig.layout.fixed_cameras ? "fixed" : "revolute";
  auto name = [&](int reading, const char* fallback) {
    const std::string own = layout.JointName(reading);
    return own.empty() ? std::string(fallback) : own;
  };
  joints.push_back(Joint(name(n + 1, "cam_left"), "head_base", "left_pan", pan, Eigen::Isometry3d::Identity(), z,
                         rig.layout.fixed_cameras ? -1 : n + 1));
  auto limit = [&](int reading) {
    const auto [lower, upper] = layout.Limit(reading);
    if (std::isfinite(lower) && std::isfinite(upper)) joints.back().lower = lower, joints.back().upper = upper;
  };
  limit(n + 1);
  joints.push_back(Joint("left_camera_joint", "left_pan", "left_camera", "fixed",
                         LinkConstant(rig, "head", 2, rig.layout.head[2]) *
                             LinkConstant(rig, "head", 3, rig.layout.head[3]),
                         z, -1));
  // Right camera: base_from_right = (Ã0·Ã1)⁻¹ = B̃1⁻¹·Rz(−θ_R)·Ã0⁻¹.
  joints.push_back(Joint(name(n, "cam_right"), "head_base", "right_pan", pan,
                         LinkConstant(rig, "head", 1, rig.layout.head[1]).inverse(), -z,
                         rig.layout.fixed_cameras ? -1 : n));
  limit(n);
  joints.push_back(Joint("right_camera_joint", "right_pan", "right_camera", "fixed",
                         LinkConstant(rig, "head", 0, rig.layout.head[0]).inverse(), z, -1));
  for (const char* cam : {"left", "right"})
    joints.push_back(Joint(std::string(cam) + "_optical_joint", std::string(cam) + "_camera",
                           std::string(cam) + "_optical", "fixed", model::CvFromAutocal().inverse(), z, -1));
  return joints;
}

bool RectifyStereo(const model::Rig& rig, const Eigen::Vector2d& head_angles, StereoRectification* out,
                   std::string* error) {
  const model::CameraLayout &cl = rig.layout.left, &cr = rig.layout.right;
  if (cl.dimensions != 2 || cr.dimensions != 2 || cl.width <= 0 || cl.height <= 0) {
    *error = "a stereo camera_info needs two-dimensional cameras with an image size";
    return false;
  }
  if (cl.width != cr.width || cl.height != cr.height) {
    *error = "the cameras' images differ in size (" + std::to_string(cl.width) + "×" + std::to_string(cl.height) +
             " and " + std::to_string(cr.width) + "×" + std::to_string(cr.height) +
             "), and OpenCV's stereoRectify takes one size for the pair";
    return false;
  }
  // OpenCV's camera frames (z forward, y down) from the base, and the right from the left.
  const std::array<Eigen::Isometry3d, 2> base_from = BaseFromCameras(rig, head_angles);
  const Eigen::Isometry3d left_from_base = model::CvFromAutocal() * base_from[0].inverse();
  const Eigen::Isometry3d right_from_base = model::CvFromAutocal() * base_from[1].inverse();
  const Eigen::Isometry3d right_from_left = right_from_base * left_from_base.inverse();
  cv::Mat K1, D1, K2, D2, R, T, R1, R2, P1, P2, Q;
  OpenCvCamera(rig, "left", &K1, &D1);
  OpenCvCamera(rig, "right", &K2, &D2);
  cv::eigen2cv(Eigen::Matrix3d(right_from_left.linear()), R);
  cv::eigen2cv(Eigen::Vector3d(right_from_left.translation()), T);
  const cv::Size size(cl.width, cl.height);
  const bool fisheye = cl.model == model::CameraModel::kEquidistant;
  if (cl.model != cr.model || D1.empty()) {
    *error = "a stereo camera_info needs two cameras of one model that OpenCV rectifies (the pair is " +
             std::string(model::CameraModelNames()(cl.model)) + " and " + model::CameraModelNames()(cr.model) +
             "; OpenCV has no double sphere)";
    return false;
  }
  // As the ROS calibrator does: principal points made equal (zero disparity
  // at infinity), only valid pixels (alpha 0; a fisheye's balance 0).
  if (fisheye)
    cv::fisheye::stereoRectify(K1, D1, K2, D2, size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, size, 0.0);
  else
    cv::stereoRectify(K1, D1, K2, D2, size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0.0);
  cv::cv2eigen(R1, out->R_left);
  cv::cv2eigen(R2, out->R_right);
  cv::cv2eigen(P1, out->P_left);
  cv::cv2eigen(P2, out->P_right);
  out->baseline = right_from_left.translation().norm();
  return true;
}

bool WriteExports(const model::Rig& rig, const std::string& dir_name, const std::string& name,
                  const Eigen::Vector2d* head_angles, std::vector<std::string>* written,
                  std::string* error, const std::string& parent) {
  const fs::path dir(dir_name);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    *error = dir_name + ": cannot create the export folder (" + ec.message() + ")";
    return false;
  }
  for (const std::string camera : {"left", "right"}) {
    const model::CameraLayout& cl = rig.layout.CameraOf(camera);
    cv::Mat K, dist;
    OpenCvCamera(rig, camera, &K, &dist);
    cv::FileStorage fsw(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fsw << "image_width" << cl.width << "image_height" << cl.height << "camera_model"
        << model::CameraModelNames()(cl.model) << "camera_matrix" << K;
    if (!dist.empty()) fsw << "distortion_coefficients" << dist;
    if (cl.model == model::CameraModel::kEquidistant) fsw << "note" << "cv::fisheye's model: D is its k1 k2 k3 k4";
    if (cl.model == model::CameraModel::kDoubleSphere) {
      const Eigen::VectorXd k = model::CameraIntrinsics(rig, camera);
      fsw << "xi" << k[model::kXi] << "alpha" << k[model::kAlpha] << "note"
          << "double sphere (Usenko et al. 2018): OpenCV and ROS have no such model, so there is no distortion "
             "vector and no camera_info";
    }
    if (cl.dimensions == 1) fsw << "note" << "one-dimensional camera: only u (row 1 of K) is meaningful";
    if (!WriteText(dir / (camera + "_camera.yaml"), fsw.releaseAndGetString(), written, error)) return false;
    if (!model::RosDistortionModel(cl.model).empty() &&
        !WriteText(dir / (camera + "_mono_camera_info.yaml"), RosCameraInfo(rig, camera, name), written, error))
      return false;
  }
  if (!WriteText(dir / "arm_links.csv", LinkTable(rig, "arm"), written, error)) return false;
  if (!WriteText(dir / "head_links.csv", LinkTable(rig, "head"), written, error)) return false;
  if (!WriteText(dir / (name + ".urdf"), Urdf(rig, name, parent), written, error)) return false;

  // Fixed cameras have one pose each: always written, at readings 0.
  const Eigen::Vector2d no_axes(0, 0);
  if (rig.layout.fixed_cameras) head_angles = &no_axes;
  if (head_angles) {
    const std::array<Eigen::Isometry3d, 2> base_from = BaseFromCameras(rig, *head_angles);
    cv::FileStorage fsw(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fsw << "cam_right" << (*head_angles)[0] << "cam_left" << (*head_angles)[1];
    for (const std::string camera : {"left", "right"}) {
      const Eigen::Isometry3d& base_from_camera = base_from[camera == "left" ? 0 : 1];
      const Eigen::Isometry3d cv_from_base = model::CvFromAutocal() * base_from_camera.inverse();
      cv::Mat R, rvec, tvec, T;
      cv::eigen2cv(Eigen::Matrix3d(cv_from_base.linear()), R);
      cv::Rodrigues(R, rvec);
      cv::eigen2cv(Eigen::Vector3d(cv_from_base.translation()), tvec);
      cv::eigen2cv(Eigen::Matrix4d(base_from_camera.matrix()), T);
      fsw << camera + "_rvec" << rvec << camera + "_tvec" << tvec << camera + "_base_from_camera" << T;
    }
    if (!WriteText(dir / "camera_poses.yaml", fsw.releaseAndGetString(), written, error)) return false;
    if (!WriteText(dir / "camera_tf.launch", StaticTfLaunch(rig, *head_angles, parent.empty() ? "head_base" : parent),
                   written, error))
      return false;
  }
  // The pair's camera_info: rectified where the cameras' poses are known,
  // else the mono ones again under the names a stereo driver loads.
  StereoRectification rectified;
  std::string why;
  const bool stereo = head_angles && RectifyStereo(rig, *head_angles, &rectified, &why);
  for (const std::string camera : {"left", "right"})
    if (!model::RosDistortionModel(rig.layout.CameraOf(camera).model).empty() &&
        !WriteText(dir / (camera + "_camera_info.yaml"), RosCameraInfo(rig, camera, name, stereo ? &rectified : nullptr),
                   written, error))
      return false;
  return true;
}

}  // namespace autocal::app
