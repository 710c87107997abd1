#include "app/initialize.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "app/export.h"
#include "model/camera_pose.h"

namespace autocal::app {

namespace {

double Value(const model::Rig& rig, const std::string& name) {
  const int i = rig.params.Find(name);
  return i < 0 ? 0.0 : rig.params[i].value;
}

void Set(model::Rig* rig, const std::string& name, double v) { rig->params[rig->params.Find(name)].value = v; }

bool AllFree(const model::Rig& rig, const std::vector<std::string>& names) {
  for (const std::string& n : names) {
    const int i = rig.params.Find(n);
    if (i < 0 || !rig.params[i].free) return false;
  }
  return true;
}

// The rest of Ã1 after its Rot(z, θ_R + θ̃1) and, for D-H, its Trans(z, s̃1):
// Trans(x,a)·Rot(x,α) (D-H) or Trans(x,a)·Rot(x,α)·Rot(y,β) (Hayati).
Eigen::Isometry3d RightAxisRest(const model::Rig& rig) {
  Eigen::Isometry3d c;
  c.matrix() = model::LinkMatrix(rig.layout.head[1], 0, 0, Value(rig, "head.1.a"), Value(rig, "head.1.alpha"),
                                 Value(rig, "head.1.beta"));
  return c;
}

struct CameraFit {
  bool ok = false;
  Eigen::Isometry3d cv_from_points;  // the pose PnP found
  double f = 0;                      // the focal length used (estimated with auto_focal)
  int inliers = 0, points = 0;
  std::string why;                   // when not ok
};

// Robust PnP of the points (in the frame the camera is fixed in) against the
// pixels, with the rig's intrinsics; with `focal`, then the focal length too.
CameraFit FitCamera(const model::Rig& rig, const std::string& cam, std::vector<cv::Point3d> points,
                    std::vector<cv::Point2d> pixels, bool focal) {
  CameraFit fit;
  fit.points = static_cast<int>(points.size());
  const model::CameraLayout& cl = cam == "left" ? rig.layout.left : rig.layout.right;
  const Eigen::VectorXd k = model::CameraIntrinsics(rig, cam);
  cv::Mat K, dist;
  cv::eigen2cv(model::Camera::CameraMatrix(k.data()), K);
  if (cl.model == model::CameraModel::kPinholeOpenCv) {
    cv::eigen2cv(Eigen::Matrix<double, 1, 5>(model::Camera::OpenCvDistortion(k.data()).transpose()), dist);
  } else {
    // Another lens: the pixels as the undistorted pinhole of the same K would
    // see them (through the model's inverse; rays past 80° off the axis
    // left out). Its f is not the pinhole's: FindStart holds it.
    dist = cv::Mat::zeros(1, 5, CV_64F);
    std::vector<cv::Point3d> kept_points;
    std::vector<cv::Point2d> kept_pixels;
    for (size_t i = 0; i < pixels.size(); ++i) {
      Eigen::Vector3d ray;
      if (!model::Unproject(cl.model, k.data(), pixels[i].x, pixels[i].y, &ray) || !(-ray.z() > 0.17)) continue;
      kept_points.push_back(points[i]);
      kept_pixels.emplace_back(k[model::kF] * ray.x() / -ray.z() - k[model::kUOff],
                               -k[model::kF] * k[model::kAspect] * ray.y() / -ray.z() - k[model::kVOff]);
    }
    fit.points = static_cast<int>(kept_points.size());
    if (kept_points.size() < 6) {
      fit.why = "fewer than 6 samples within 80° of the lens's axis";
      return fit;
    }
    points = kept_points, pixels = kept_pixels;
  }
  // Mistracked samples and a focal length 20 % off both move pixels; a
  // threshold of 4 % of the image keeps the bulk.
  const double size = std::max(cl.width, cl.height) > 0 ? std::max(cl.width, cl.height) : 1000.0;
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  try {
    if (!cv::solvePnPRansac(points, pixels, K, dist, rvec, tvec, false, 500, 0.04 * size, 0.999, inliers,
                            cv::SOLVEPNP_EPNP) ||
        inliers.size() < 6) {
      fit.why = "PnP found no consistent pose";
      return fit;
    }
    std::vector<cv::Point3d> in_points;
    std::vector<cv::Point2d> in_pixels;
    for (int i : inliers) in_points.push_back(points[i]), in_pixels.push_back(pixels[i]);
    if (focal && cl.width > 0 && cl.height > 0) {
      // One view of non-planar points: calibrateCamera needs a guess and
      // here changes only f (aspect, principal point, distortion held).
      std::vector<std::vector<cv::Point3f>> obj(1);
      std::vector<std::vector<cv::Point2f>> img(1);
      for (size_t i = 0; i < in_points.size(); ++i) {
        obj[0].emplace_back(static_cast<float>(in_points[i].x), static_cast<float>(in_points[i].y),
                            static_cast<float>(in_points[i].z));
        img[0].emplace_back(static_cast<float>(in_pixels[i].x), static_cast<float>(in_pixels[i].y));
      }
      std::vector<cv::Mat> rvecs, tvecs;
      cv::Mat K2 = K.clone(), dist2 = dist.clone();
      cv::calibrateCamera(obj, img, cv::Size(cl.width, cl.height), K2, dist2, rvecs, tvecs,
                          cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_ASPECT_RATIO | cv::CALIB_FIX_PRINCIPAL_POINT |
                              cv::CALIB_FIX_TANGENT_DIST | cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3);
      if (K2.at<double>(0, 0) > 0 && std::isfinite(K2.at<double>(0, 0))) {
        K = K2;
        rvec = rvecs[0], tvec = tvecs[0];
      }
    }
    cv::solvePnP(in_points, in_pixels, K, dist, rvec, tvec, true, cv::SOLVEPNP_ITERATIVE);
  } catch (const cv::Exception& e) {
    fit.why = std::string("OpenCV refused the points (") + e.err + ")";
    return fit;
  }
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  cv::cv2eigen(R, r);
  cv::cv2eigen(tvec, t);
  fit.cv_from_points = Eigen::Isometry3d::Identity();
  fit.cv_from_points.linear() = r;
  fit.cv_from_points.translation() = t;
  fit.f = K.at<double>(0, 0);
  fit.inliers = static_cast<int>(inliers.size());
  fit.ok = fit.cv_from_points.matrix().allFinite() && fit.f > 0;
  if (!fit.ok) fit.why = "PnP gave no finite pose";
  return fit;
}

}  // namespace

bool Start::NominalFarFromData() const {
  return !(rms_nominal <= 20) || unprojected_nominal * 10 > samples;
}

double ImageRms(const model::Rig& rig, const std::vector<model::Sample>& samples, int* unprojected) {
  const model::LoopModel loop(rig.layout);
  const Eigen::VectorXd v = rig.params.Values();
  const int m = loop.ResidualSize(model::ResidualKind::kImage);
  std::vector<double> r(m);
  double sum = 0;
  long count = 0;
  *unprojected = 0;
  for (const model::Sample& s : samples) {
    if (loop.Evaluate(model::ResidualKind::kImage, v.data(), s, r.data()) != model::EvalStatus::kOk) {
      ++*unprojected;
      continue;
    }
    for (double x : r) sum += x * x;
    count += m;
  }
  return count > 0 ? std::sqrt(sum / count) : std::numeric_limits<double>::infinity();
}

namespace {

// One camera's pose (and with `focal` its f) from PnP on the samples' tips
// through the nominal arm, into `start`; what was done, or why not, a line
// of `note`.
void StartCamera(const model::Rig& nominal, const std::string& cam, const std::vector<model::Sample>& samples,
                 bool focal, const std::string& unit, model::Rig* start_rig, std::ostringstream* note_out) {
  model::Rig& start = *start_rig;
  std::ostringstream& note = *note_out;
  const model::LoopModel loop(nominal.layout);
  const Eigen::VectorXd v = nominal.params.Values();
  const int n = nominal.layout.NumJoints();
  const Eigen::Isometry3d rest = RightAxisRest(nominal);
  const bool left = cam == "left";
  const model::CameraLayout& cl = left ? nominal.layout.left : nominal.layout.right;
  // The camera's six pose parameters, in DecomposeZxzPose's order; a Hayati
  // head.1 has no s, so the right camera then has five.
  std::vector<std::string> pose = model::PoseParameterNames(cam);
  const bool right_dh = nominal.layout.head[1] == model::Convention::kDH;
  if (!left && !right_dh) pose.pop_back();
  const bool dh = nominal.layout.head[left ? 2 : 0] == model::Convention::kDH &&
                  (!left || nominal.layout.head[3] == model::Convention::kDH);
  if (cl.dimensions != 2 || !dh || !AllFree(nominal, pose)) {
    note << cam << " camera: left at its nominal pose ("
         << (cl.dimensions != 2 ? "one-dimensional" : !dh ? "its head links are not D-H" : "its pose is fixed")
         << ")\n";
    return;
  }
  // The tips, in the frame the camera is fixed in.
  std::vector<cv::Point3d> points;
  std::vector<cv::Point2d> pixels;
  for (const model::Sample& s : samples) {
    const Eigen::Vector3d tip = loop.Tip(v.data(), s.readings.data(), nullptr, nullptr, 0, s.point);
    const Eigen::Vector3d p = left ? Eigen::Vector3d(Eigen::AngleAxisd(-s.readings[n + 1], Eigen::Vector3d::UnitZ()) * tip)
                                   : Eigen::Vector3d(Eigen::AngleAxisd(s.readings[n], Eigen::Vector3d::UnitZ()) * (rest * tip));
    points.emplace_back(p.x(), p.y(), p.z());
    pixels.emplace_back(left ? s.u_left : s.u_right, left ? s.v_left : s.v_right);
  }
  if (points.size() < 6) {
    note << cam << " camera: left at its nominal pose (" << points.size() << " samples; PnP needs 6)\n";
    return;
  }
  // The focal length is fitted as a pinhole's, for a pinhole only.
  const bool fit_f = focal && AllFree(nominal, {model::CameraParameterName(cam, model::kF)}) &&
                     nominal.layout.CameraOf(cam).model == model::CameraModel::kPinholeOpenCv;
  const CameraFit fit = FitCamera(nominal, cam, points, pixels, fit_f);
  if (!fit.ok) {
    note << cam << " camera: left at its nominal pose (" << fit.why << ")\n";
    return;
  }
  // autocal's camera frame from the fitted frame, then the head parameters.
  const Eigen::Isometry3d camera_from_points = model::CvFromAutocal().inverse() * fit.cv_from_points;
  // The form nearest the nominal values (the other is the same pose with
  // θ + π, α → −α: far from the nominal rig in parameter space).
  std::array<double, 6> nominal_values{};
  for (size_t k = 0; k < pose.size(); ++k) nominal_values[k] = Value(nominal, pose[k]);
  const std::array<double, 6> d =
      model::DecomposeZxzPose(left ? camera_from_points.inverse() : camera_from_points, &nominal_values);
  for (size_t k = 0; k < pose.size(); ++k) Set(&start, pose[k], d[k]);
  if (fit_f) Set(&start, model::CameraParameterName(cam, model::kF), fit.f);
  const double moved = (model::CameraPose(start, cam, Eigen::VectorXd::Zero(nominal.layout.NumReadings())).translation() -
                        model::CameraPose(nominal, cam, Eigen::VectorXd::Zero(nominal.layout.NumReadings())).translation())
                           .norm();
  note << cam << " camera: pose from PnP on " << fit.inliers << " of " << fit.points << " samples (moved "
       << std::round(moved * 1000) / 1000 << " " << unit << ")";
  if (fit_f)
    note << ", f " << std::round(Value(nominal, model::CameraParameterName(cam, model::kF))) << " → " << std::round(fit.f);
  if (!left && !right_dh) note << "; its shift along the right axis stays nominal (Hayati head.1)";
  note << "\n";
}

}  // namespace

Start FindStart(const model::Rig& nominal, const std::vector<model::Sample>& samples,
                solver::CalibrationOptions::Initialize mode, const std::string& unit) {
  Start out;
  out.rig = nominal;
  out.samples = static_cast<int>(samples.size());
  out.rms_nominal = out.rms_start = ImageRms(nominal, samples, &out.unprojected_nominal);
  out.unprojected_start = out.unprojected_nominal;
  if (mode == solver::CalibrationOptions::Initialize::kNone || samples.empty()) return out;
  const bool focal = mode == solver::CalibrationOptions::Initialize::kAutoFocal;

  model::Rig start = nominal;
  std::ostringstream note;
  for (const std::string cam : {"left", "right"}) StartCamera(nominal, cam, samples, focal, unit, &start, &note);
  int unprojected = 0;
  const double rms = ImageRms(start, samples, &unprojected);
  // Kept only when it fits better: fewer samples behind a camera, or as few
  // and a smaller RMS.
  if (unprojected < out.unprojected_nominal || (unprojected == out.unprojected_nominal && rms < out.rms_nominal)) {
    out.rig = start;
    out.rms_start = rms;
    out.unprojected_start = unprojected;
    out.initialized = true;
  } else {
    note << "the nominal rig fits the data as well (RMS " << out.rms_nominal << " px against " << rms
         << " px): starting from it\n";
  }
  out.note = note.str();
  return out;
}

}  // namespace autocal::app
