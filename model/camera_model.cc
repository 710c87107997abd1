// The runtime camera model: each function calls the model's own
// (model/camera.h).
#include <algorithm>
#include <type_traits>

#include "model/camera.h"

namespace autocal::model {

const Names<CameraModel>& CameraModelNames() {
  static const Names<CameraModel> names{{CameraModel::kPinholeOpenCv, PinholeOpenCvCamera::Name()},
                                        {CameraModel::kRationalOpenCv, RationalOpenCvCamera::Name()},
                                        {CameraModel::kEquidistant, EquidistantCamera::Name()},
                                        {CameraModel::kDoubleSphere, DoubleSphereCamera::Name()}};
  return names;
}

int NumCameraParameters(CameraModel m) {
  return WithModel(m, [](auto model) { return decltype(model)::kNumParameters; });
}

const std::vector<std::string>& CameraParameterNames(CameraModel m) {
  return WithModel(m, [](auto model) -> const std::vector<std::string>& { return decltype(model)::ParameterNames(); });
}

namespace {

// The model's Project with its fixed-size Jacobian copied into d_k.
template <typename Model>
bool ProjectInto(const double* k, const Eigen::Vector3d& p, Eigen::Vector2d* uv, CameraJacobianPoint* d_point,
                 CameraJacobian* d_k) {
  typename Model::JacobianIntrinsics J;
  if (!Model::Project(k, p, uv, d_point, d_k ? &J : nullptr)) return false;
  if (d_k) *d_k = J;
  return true;
}

// The centroid's offset from Project(p) in the model's normalised image
// (f = aspect = 1, no offsets), which the image's affine part only scales:
// BallCentroid weighs by the image's area scale, and f²·aspect cancels.
template <typename Model>
bool CentroidOffset(const double* k, const Eigen::Vector3d& p, double radius, Eigen::Vector2d* offset) {
  double unit[kMaxCameraParams];
  std::copy(k, k + Model::kNumParameters, unit);
  unit[kF] = 1, unit[kAspect] = 1, unit[kUOff] = 0, unit[kVOff] = 0;
  Eigen::Vector2d centre, centroid;
  if (!Model::Project(unit, p, &centre) || !BallCentroid<Model>(unit, p, radius, &centroid)) return false;
  *offset = centroid - centre;
  return true;
}

template <typename Model>
bool ProjectBallOf(const double* k, const Eigen::Vector3d& p, double radius, Eigen::Vector2d* uv,
                   CameraJacobianPoint* d_point, CameraJacobian* d_k, unsigned lens_columns) {
  if constexpr (std::is_same_v<Model, PinholeOpenCvCamera>) {
    CameraJacobianIntrinsics J;
    if (!Model::ProjectBall(k, p, radius, uv, d_point, d_k ? &J : nullptr, lens_columns)) return false;
    if (d_k) *d_k = J;
    return true;
  } else {
    if (!ProjectInto<Model>(k, p, uv, d_point, d_k)) return false;
    if (!(radius > 0)) return true;
    Eigen::Vector2d offset;
    if (!CentroidOffset<Model>(k, p, radius, &offset)) return false;
    const double f = k[kF], fy = k[kF] * k[kAspect];
    *uv += Eigen::Vector2d(f * offset.x(), fy * offset.y());
    // The offset is small and smooth (its stencil turns with p): forward
    // differences, checked with the whole row against central differences.
    auto add_column = [&](auto column, const Eigen::Vector2d& d) { column += Eigen::Vector2d(f * d.x(), fy * d.y()); };
    if (d_point) {
      const double step = 1e-7 * p.norm();
      for (int i = 0; i < 3; ++i) {
        Eigen::Vector3d plus = p;
        plus[i] += step;
        Eigen::Vector2d o;
        if (CentroidOffset<Model>(k, plus, radius, &o)) add_column(d_point->col(i), (o - offset) / step);
      }
    }
    if (d_k) {
      CameraJacobian& J = *d_k;
      J(0, kF) += offset.x(), J(1, kF) += k[kAspect] * offset.y(), J(1, kAspect) += f * offset.y();
      double plus[kMaxCameraParams];
      std::copy(k, k + Model::kNumParameters, plus);
      for (int c = kK1; c < Model::kNumParameters; ++c) {
        if (!(lens_columns & (1u << c))) continue;
        const double step = 1e-7;
        plus[c] = k[c] + step;
        Eigen::Vector2d o;
        if (CentroidOffset<Model>(plus, p, radius, &o)) add_column(J.col(c), (o - offset) / step);
        plus[c] = k[c];
      }
    }
    return true;
  }
}

}  // namespace

bool Project(CameraModel m, const double* k, const Eigen::Vector3d& p, Eigen::Vector2d* uv,
             CameraJacobianPoint* d_point, CameraJacobian* d_intrinsics) {
  return WithModel(m, [&](auto model) { return ProjectInto<decltype(model)>(k, p, uv, d_point, d_intrinsics); });
}

bool ProjectBall(CameraModel m, const double* k, const Eigen::Vector3d& p, double radius, Eigen::Vector2d* uv,
                 CameraJacobianPoint* d_point, CameraJacobian* d_intrinsics, unsigned lens_columns) {
  return WithModel(m, [&](auto model) {
    return ProjectBallOf<decltype(model)>(k, p, radius, uv, d_point, d_intrinsics, lens_columns);
  });
}

bool Unproject(CameraModel m, const double* k, double u, double v, Eigen::Vector3d* ray) {
  return WithModel(m, [&](auto model) {
    using Model = decltype(model);
    if constexpr (std::is_same_v<Model, DoubleSphereCamera>) {
      return Model::Unproject(k, u, v, ray);
    } else {
      // Newton's inverse: where it did not converge (past where the lens's
      // image turns back) no ray images at (u, v).
      *ray = Model::Unproject(k, u, v);
      Eigen::Vector2d back;
      return ray->allFinite() && Model::Project(k, *ray, &back) && (back - Eigen::Vector2d(u, v)).norm() < 1e-6;
    }
  });
}

std::vector<double> OpenCvDistortion(CameraModel m, const double* k) {
  return WithModel(m, [&](auto model) -> std::vector<double> {
    using Model = decltype(model);
    if constexpr (std::is_same_v<Model, DoubleSphereCamera>) {
      return {};
    } else {
      const auto d = Model::OpenCvDistortion(k);
      return std::vector<double>(d.data(), d.data() + d.size());
    }
  });
}

std::string RosDistortionModel(CameraModel m) {
  return WithModel(m, [](auto model) -> std::string {
    using Model = decltype(model);
    if constexpr (std::is_same_v<Model, DoubleSphereCamera>) return "";
    else return Model::RosDistortionModel();
  });
}

}  // namespace autocal::model
