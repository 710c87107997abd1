#include "model/loop.h"

#include "base/numbers.h"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "model/camera.h"
#include "base/check.h"

namespace autocal::model {

const Names<ResidualKind>& ResidualKindNames() {
  static const Names<ResidualKind> names{{ResidualKind::kImage, "image"}, {ResidualKind::kTask, "task"}};
  return names;
}

const char* EvalStatusMessage(EvalStatus s) {
  switch (s) {
    case EvalStatus::kOk:
      return "ok";
    case EvalStatus::kBehindLeft:
      return "the tip is behind the left camera";
    case EvalStatus::kBehindRight:
      return "the tip is behind the right camera";
    case EvalStatus::kParallelRays:
      return "the two lines of sight are parallel, so the tip cannot be triangulated";
  }
  return "?";
}

namespace {

// Scratch space reused across calls on the same thread (no allocation per sample).
struct Scratch {
  std::vector<FactorPose> arm, arm_right, left, right;
  Eigen::VectorXd q_left, q_right, qdot_left, qdot_right;  // a timed sample's readings per camera
  std::vector<TrigCache> arm_trig;  // one per point's chain
  TrigCache left_trig, right_trig;
  TrigCache* ArmTrig(int point) {
    if (static_cast<int>(arm_trig.size()) <= point) arm_trig.resize(point + 1);
    return &arm_trig[point];
  }
};
Scratch& ThreadScratch() {
  thread_local Scratch scratch;
  return scratch;
}

using LineOfSightJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxCameraParams>;

// The line of sight m of image point (u, v) in the camera frame (its scale
// free: the triangulation takes any) and ∂m/∂k. The pinhole's is eq. (9)'s
// (UndistortedRay: the solver refuses its distortion with this residual).
// Any other model's is its inverse, whose derivative follows from
// Project(k, m) = (u, v): ∂uv/∂p·dm = −∂uv/∂k, with dm ⟂ m (a change along
// m is one of scale). False where no ray is.
bool LineOfSight(CameraModel model, const double* k, double u, double v, Eigen::Vector3d* m,
                 LineOfSightJacobian* dm) {
  if (model == CameraModel::kPinholeOpenCv) {
    Eigen::Matrix<double, 3, kNumCameraParams> d;
    *m = PinholeOpenCvCamera::UndistortedRay(k, u, v, dm ? &d : nullptr);
    if (dm) {
      dm->setZero(3, NumCameraParameters(model));
      dm->leftCols<kNumCameraParams>() = d;
    }
    return true;
  }
  if (!Unproject(model, k, u, v, m)) return false;
  if (!dm) return true;
  Eigen::Vector2d uv;
  CameraJacobianPoint dp;
  CameraJacobian dk;
  if (!Project(model, k, *m, &uv, &dp, &dk)) return false;
  Eigen::Matrix3d A;
  A << dp, m->transpose();
  LineOfSightJacobian b(3, dk.cols());
  b << -dk, Eigen::RowVectorXd::Zero(dk.cols());
  *dm = A.partialPivLu().solve(b);
  return true;
}

// The unit image direction in which the tip moves toward the wrist: its
// displacement from the axis of the last joint that turns it (the origin of
// that joint's rotation factor), through `g`, the projection's derivative
// in the base frame. Zero where the tip lies on that axis or no joint turns
// the chain. A one-dimensional camera's (`dimensions` 1) is ±1 along u.
Eigen::Vector2d TowardWrist(const std::vector<FactorPose>& factors, const Chain& chain, const Eigen::Vector3d& tip,
                            const Eigen::Matrix<double, 2, 3>& g, int dimensions) {
  for (int k = static_cast<int>(factors.size()) - 1; k >= 0; --k) {
    if (chain.elements()[k].reading < 0 || !factors[k].rotation) continue;
    Eigen::Vector2d d = g * (factors[k].origin - tip);
    if (dimensions == 1) d[1] = 0;
    const double n = d.norm();
    return n > 0 ? Eigen::Vector2d(d / n) : Eigen::Vector2d::Zero();
  }
  return Eigen::Vector2d::Zero();
}

}  // namespace

LoopModel::LoopModel(const RigLayout& layout) : layout_(layout), table_(layout) {
  arm_.resize(layout.NumTargets());
  for (int k = 0; k < layout.NumTargets(); ++k) {
    // The target's arm, to its last joint's link, then the tip's link or
    // the point's own, which turns with joint N like arm.N.
    const int a = layout.TargetArm(k), n = layout.ArmJoints(a);
    const std::string chain = layout.ArmPrefix(a);
    for (int j = 0; j < n; ++j)
      arm_[k].AppendLink(table_, chain, j, layout.ArmLinks(a)[j], j == 0 ? -1 : j - 1, false);
    if (k == 0 || k >= layout.NumPoints()) arm_[k].AppendLink(table_, chain, n, layout.ArmLinks(a)[n], n - 1, false);
    else arm_[k].AppendLink(table_, "point", k, Convention::kDH, n - 1, false);
  }
  const int n = layout.NumJoints();
  const int cam_right = n, cam_left = n + 1;
  left_.AppendLink(table_, "head", 2, layout.head[2], cam_left, false);
  left_.AppendLink(table_, "head", 3, layout.head[3], -1, false);
  right_.AppendLink(table_, "head", 1, layout.head[1], cam_right, true);
  right_.AppendLink(table_, "head", 0, layout.head[0], -1, true);
  left_k_ = table_.CameraIndex("left", kF);
  right_k_ = table_.CameraIndex("right", kF);
  left_dt_ = table_.Find(ClockParameterName(kLeftTimeOffset));
  right_dt_ = table_.Find(ClockParameterName(kRightTimeOffset));
  left_drift_ = table_.Find(ClockParameterName(kLeftTimeDrift));
  right_drift_ = table_.Find(ClockParameterName(kRightTimeDrift));
  left_shift_ = table_.Find(TipShiftParameterNames()[0]);
  right_shift_ = table_.Find(TipShiftParameterNames()[1]);
}

double LoopModel::LogTime(const double* params, const Sample& s, int camera) const {
  const double offset = params[camera == 0 ? left_dt_ : right_dt_];
  return s.t + offset + params[camera == 0 ? left_drift_ : right_drift_] * (s.t + offset - s.log->begin());
}

double MedianSigma(const std::vector<Sample>& samples) {
  std::vector<double> given;
  for (const Sample& s : samples)
    if (s.sigma > 0) given.push_back(s.sigma);
  return given.empty() ? 0 : Median(given);
}

double WeightBySigma(std::vector<Sample>* samples) {
  const double ref = MedianSigma(*samples);
  for (Sample& s : *samples) s.weight = WeightOf(s, ref);
  return ref;
}

int LoopModel::ResidualSize(ResidualKind kind) const {
  return kind == ResidualKind::kTask ? 3 : layout_.left.dimensions + layout_.right.dimensions;
}

const Chain& LoopModel::ArmTo(int point) const {
  AUTOCAL_CHECK(point >= 0 && point < static_cast<int>(arm_.size()),
                "target " << point << " of a rig with " << arm_.size() << " (its arms' tips and points)");
  return arm_[point];
}

Eigen::Isometry3d LoopModel::BaseFromTip(const double* params, const double* readings, int point) const {
  return ArmTo(point).Evaluate(params, readings);
}
Eigen::Isometry3d LoopModel::BaseFromLeft(const double* params, const double* readings) const {
  return left_.Evaluate(params, readings);
}
Eigen::Isometry3d LoopModel::BaseFromRight(const double* params, const double* readings) const {
  return right_.Evaluate(params, readings);
}

Eigen::Vector3d LoopModel::Tip(const double* params, const double* readings, double* J,
                               const int* column_of, int nc, int point) const {
  Scratch& w = ThreadScratch();
  const Eigen::Vector3d tip =
      ArmTo(point).Evaluate(params, readings, J ? &w.arm : nullptr, w.ArmTrig(point)).translation();
  if (!J) return tip;
  std::fill(J, J + 3 * nc, 0.0);
  for (const FactorPose& f : w.arm) {
    const int c = column_of[f.param];
    if (c < 0) continue;
    const Eigen::Vector3d v = PointVelocity(f, tip);
    for (int i = 0; i < 3; ++i) J[i * nc + c] += v[i];
  }
  return tip;
}

Prediction LoopModel::Predict(const double* params, const Eigen::VectorXd& readings, int point) const {
  AUTOCAL_CHECK(readings.size() == layout_.NumReadings(), "readings of size " << readings.size());
  Prediction out;
  const bool shift = left_shift_ >= 0;
  std::vector<FactorPose> factors;
  out.tip_in_base = ArmTo(point).Evaluate(params, readings.data(), shift ? &factors : nullptr).translation();
  const Eigen::Isometry3d base_from_left = BaseFromLeft(params, readings.data());
  const Eigen::Isometry3d base_from_right = BaseFromRight(params, readings.data());
  out.tip_in_left = base_from_left.inverse() * out.tip_in_base;
  out.tip_in_right = base_from_right.inverse() * out.tip_in_base;
  const double ball = point == 0 ? layout_.tip_radius : 0.0;
  CameraJacobianPoint dl, dr;
  out.in_front_left = ProjectBall(layout_.left.model, params + left_k_, out.tip_in_left, ball, &out.uv_left,
                                  shift ? &dl : nullptr);
  out.in_front_right = ProjectBall(layout_.right.model, params + right_k_, out.tip_in_right, ball, &out.uv_right,
                                   shift ? &dr : nullptr);
  // Where the tracker sees the tip: shifted as the image residual shifts it.
  if (shift && out.in_front_left)
    out.uv_left += params[left_shift_] * TowardWrist(factors, ArmTo(point), out.tip_in_base,
                                                     dl * base_from_left.linear().transpose(), layout_.left.dimensions);
  if (shift && out.in_front_right)
    out.uv_right += params[right_shift_] * TowardWrist(factors, ArmTo(point), out.tip_in_base,
                                                       dr * base_from_right.linear().transpose(),
                                                       layout_.right.dimensions);
  return out;
}

Eigen::VectorXd LoopModel::SampleReadings(const double* params, const Sample& s, int camera) const {
  if (left_dt_ < 0 || !s.Timed()) return s.readings;
  Eigen::VectorXd q;
  s.log->At(LogTime(params, s, camera), &q);
  return q;
}

Prediction LoopModel::PredictSample(const double* params, const Sample& s) const {
  Prediction out = Predict(params, SampleReadings(params, s, 0), s.point);
  if (left_dt_ >= 0 && s.Timed()) {
    const Prediction right = Predict(params, SampleReadings(params, s, 1), s.point);
    out.tip_in_right = right.tip_in_right;
    out.uv_right = right.uv_right;
    out.in_front_right = right.in_front_right;
  }
  return out;
}

EvalStatus LoopModel::Evaluate(ResidualKind kind, const double* params, const Sample& sample,
                               double* residual, double* jacobian, const int* column_of,
                               int num_columns) const {
  AUTOCAL_CHECK(sample.readings.size() == layout_.NumReadings(),
                "sample with " << sample.readings.size() << " readings");
  AUTOCAL_CHECK(!jacobian || column_of, "a Jacobian needs its column map");
  if (jacobian) std::fill(jacobian, jacobian + ResidualSize(kind) * num_columns, 0.0);
  return kind == ResidualKind::kImage
             ? EvaluateImage(params, sample, residual, jacobian, column_of, num_columns)
             : EvaluateTask(params, sample, residual, jacobian, column_of, num_columns);
}


// Longer than most, on purpose: the residual and every block of its
// Jacobian come from the same intermediate values (the chains' factor poses,
// the projections' derivatives, the timed readings' velocities), which a
// split would have to hand around; each block names its equations.
EvalStatus LoopModel::EvaluateImage(const double* params, const Sample& s, double* r, double* J,
                                    const int* column_of, int nc) const {
  Scratch& w = ThreadScratch();
  // A timed sample's cameras see the arm at their own times (t + offset), so
  // each camera gets its own readings and its own tip; otherwise both share
  // the sample's readings and one tip.
  const bool timed = left_dt_ >= 0 && s.Timed();
  const double* q_l = s.readings.data();
  const double* q_r = q_l;
  if (timed) {
    s.log->At(LogTime(params, s, 0), &w.q_left, J ? &w.qdot_left : nullptr);
    s.log->At(LogTime(params, s, 1), &w.q_right, J ? &w.qdot_right : nullptr);
    AUTOCAL_CHECK(w.q_left.size() == s.readings.size(), "a joint log with " << w.q_left.size() << " readings");
    q_l = w.q_left.data(), q_r = w.q_right.data();
  }
  const Chain& arm = ArmTo(s.point);
  // The tip shift needs the arm's factors (the last joint's axis) and the
  // projections' derivatives (the link's image) for the residual too.
  const bool shift = left_shift_ >= 0;
  const bool factors = J || shift;
  const Eigen::Vector3d tip_l =
      arm.Evaluate(params, q_l, factors ? &w.arm : nullptr, w.ArmTrig(s.point)).translation();
  const Eigen::Vector3d tip_r =
      timed ? arm.Evaluate(params, q_r, factors ? &w.arm_right : nullptr, w.ArmTrig(s.point)).translation()
            : tip_l;
  const Eigen::Isometry3d base_from_left = left_.Evaluate(params, q_l, J ? &w.left : nullptr, &w.left_trig);
  const Eigen::Isometry3d base_from_right = right_.Evaluate(params, q_r, J ? &w.right : nullptr, &w.right_trig);
  const Eigen::Matrix3d left_from_base = base_from_left.linear().transpose();
  const Eigen::Matrix3d right_from_base = base_from_right.linear().transpose();
  const Eigen::Vector3d tip_left = left_from_base * (tip_l - base_from_left.translation());
  const Eigen::Vector3d tip_right = right_from_base * (tip_r - base_from_right.translation());

  Eigen::Vector2d uv_l, uv_r;
  CameraJacobianPoint dl_point, dr_point;
  CameraJacobian dl_k, dr_k;
  const double ball = s.point == 0 ? layout_.tip_radius : 0.0;  // the tip's ball (rig.tip_radius)
  const CameraModel ml = layout_.left.model, mr = layout_.right.model;
  const int nl = NumCameraParameters(ml), nr = NumCameraParameters(mr);
  // The ball's lens share's derivatives only in the free lens coefficients.
  auto free_lens = [&](int k0, int n) {
    unsigned bits = 0;
    if (J)
      for (int c = kK1; c < n; ++c) bits |= column_of[k0 + c] >= 0 ? 1u << c : 0u;
    return bits;
  };
  if (!ProjectBall(ml, params + left_k_, tip_left, ball, &uv_l, factors ? &dl_point : nullptr,
                   J ? &dl_k : nullptr, free_lens(left_k_, nl)))
    return EvalStatus::kBehindLeft;
  if (!ProjectBall(mr, params + right_k_, tip_right, ball, &uv_r, factors ? &dr_point : nullptr,
                   J ? &dr_k : nullptr, free_lens(right_k_, nr)))
    return EvalStatus::kBehindRight;
  // The projections' derivatives in the base frame, where they were taken.
  Eigen::Matrix<double, 2, 3> gl = Eigen::Matrix<double, 2, 3>::Zero(), gr = gl;
  if (factors) gl = dl_point * left_from_base, gr = dr_point * right_from_base;
  Eigen::Vector2d toward_wrist_l = Eigen::Vector2d::Zero(), toward_wrist_r = Eigen::Vector2d::Zero();
  if (shift) {
    toward_wrist_l = TowardWrist(w.arm, arm, tip_l, gl, layout_.left.dimensions);
    toward_wrist_r = TowardWrist(timed ? w.arm_right : w.arm, arm, tip_r, gr, layout_.right.dimensions);
    uv_l += params[left_shift_] * toward_wrist_l;
    uv_r += params[right_shift_] * toward_wrist_r;
  }

  const int dl = layout_.left.dimensions, dr = layout_.right.dimensions;
  const int row_r = dl;  // first row of the right camera
  const double wt = s.weight;
  r[0] = wt * (uv_l[0] - s.u_left);
  if (dl == 2) r[1] = wt * (uv_l[1] - s.v_left);
  r[row_r] = wt * (uv_r[0] - s.u_right);
  if (dr == 2) r[row_r + 1] = wt * (uv_r[1] - s.v_right);
  if (!J) return EvalStatus::kOk;

  auto put = [&](int param, const Eigen::Vector2d& d_left, const Eigen::Vector2d& d_right) {
    const int c = param < 0 ? -1 : column_of[param];
    if (c < 0) return;
    J[0 * nc + c] += wt * d_left[0];
    if (dl == 2) J[1 * nc + c] += wt * d_left[1];
    J[row_r * nc + c] += wt * d_right[0];
    if (dr == 2) J[(row_r + 1) * nc + c] += wt * d_right[1];
  };
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  // Arm parameters move the tip (eqs. 20–22) and so both projections.
  if (!timed) {
    for (const FactorPose& f : w.arm) {
      if (column_of[f.param] < 0) continue;
      const Eigen::Vector3d v = PointVelocity(f, tip_l);
      put(f.param, gl * v, gr * v);
    }
  } else {
    for (const FactorPose& f : w.arm)
      if (column_of[f.param] >= 0) put(f.param, gl * PointVelocity(f, tip_l), zero);
    for (const FactorPose& f : w.arm_right)
      if (column_of[f.param] >= 0) put(f.param, zero, gr * PointVelocity(f, tip_r));
  }
  // Head parameters move one camera frame; the tip moves the opposite way in it.
  for (const FactorPose& f : w.left) {
    if (column_of[f.param] < 0) continue;
    put(f.param, -(gl * PointVelocity(f, tip_l)), zero);
  }
  for (const FactorPose& f : w.right) {
    if (column_of[f.param] < 0) continue;
    put(f.param, zero, -(gr * PointVelocity(f, tip_r)));
  }
  for (int k = 0; k < nl; ++k) put(left_k_ + k, dl_k.col(k), zero);
  for (int k = 0; k < nr; ++k) put(right_k_ + k, zero, dr_k.col(k));
  if (shift) {
    put(left_shift_, toward_wrist_l, zero);
    put(right_shift_, zero, toward_wrist_r);
  }
  // A time offset moves every reading along the log: the tip's velocity from
  // the joints' velocities, less the camera frame's.
  if (timed) {
    auto along = [](const std::vector<FactorPose>& factors, const Chain& chain, const Eigen::VectorXd& qdot,
                    const Eigen::Vector3d& x) {
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      for (size_t k = 0; k < factors.size(); ++k) {
        const int reading = chain.elements()[k].reading;
        if (reading >= 0 && qdot[reading] != 0) v += PointVelocity(factors[k], x) * qdot[reading];
      }
      return v;
    };
    const Eigen::Vector2d d_left =
        gl * (along(w.arm, arm, w.qdot_left, tip_l) - along(w.left, left_, w.qdot_left, tip_l));
    const Eigen::Vector2d d_right =
        gr * (along(w.arm_right, arm, w.qdot_right, tip_r) - along(w.right, right_, w.qdot_right, tip_r));
    // t_log = t + offset + drift · (t + offset − t_0): an offset moves it by
    // 1 + drift, a drift rate by the log's time since t_0.
    put(left_dt_, (1 + params[left_drift_]) * d_left, zero);
    put(right_dt_, zero, (1 + params[right_drift_]) * d_right);
    const double t0 = s.log->begin();
    put(left_drift_, (s.t + params[left_dt_] - t0) * d_left, zero);
    put(right_drift_, zero, (s.t + params[right_dt_] - t0) * d_right);
  }
  return EvalStatus::kOk;
}

EvalStatus LoopModel::EvaluateTask(const double* params, const Sample& s, double* r, double* J,
                                   const int* column_of, int nc) const {
  Scratch& w = ThreadScratch();
  const double* q = s.readings.data();
  const Eigen::Isometry3d base_from_tip = ArmTo(s.point).Evaluate(params, q, J ? &w.arm : nullptr, w.ArmTrig(s.point));
  const Eigen::Isometry3d base_from_left = left_.Evaluate(params, q, J ? &w.left : nullptr, &w.left_trig);
  const Eigen::Isometry3d base_from_right = right_.Evaluate(params, q, J ? &w.right : nullptr, &w.right_trig);
  const Eigen::Vector3d x_arm = base_from_tip.translation();  // x̂, eq. (2)
  const Eigen::Vector3d l = base_from_left.translation();     // eq. (8)
  const Eigen::Vector3d rr = base_from_right.translation();
  const Eigen::Matrix3d& R_L = base_from_left.linear();
  const Eigen::Matrix3d& R_R = base_from_right.linear();

  LineOfSightJacobian dm_l, dm_r;
  const double v_l = layout_.left.dimensions == 2 ? s.v_left : 0.0;
  const double v_r = layout_.right.dimensions == 2 ? s.v_right : 0.0;
  Eigen::Vector3d m_l, m_r;
  if (!LineOfSight(layout_.left.model, params + left_k_, s.u_left, v_l, &m_l, J ? &dm_l : nullptr))
    return EvalStatus::kBehindLeft;
  if (!LineOfSight(layout_.right.model, params + right_k_, s.u_right, v_r, &m_r, J ? &dm_r : nullptr))
    return EvalStatus::kBehindRight;
  const Eigen::Vector3d u_L = -R_L * m_l;  // eq. (9)
  const Eigen::Vector3d u_R = -R_R * m_r;  // eq. (10)
  const Eigen::Vector3d p = rr - l;        // left focal point → right focal point, eq. (7)

  // Eq. (12): c = (u_R×u_L)·(u_R×p) / |u_R×u_L|².
  const Eigen::Vector3d n = u_R.cross(u_L);
  const Eigen::Vector3d urp = u_R.cross(p);
  const double D = n.squaredNorm();
  if (!(D > 1e-300)) return EvalStatus::kParallelRays;
  const double c = n.dot(urp) / D;
  const Eigen::Vector3d x_cam = l + c * u_L;  // x̃, eq. (11)
  const Eigen::Vector3d delta = x_cam - x_arm;  // Δx, eq. (13)
  for (int i = 0; i < 3; ++i) r[i] = delta[i];
  if (!J) return EvalStatus::kOk;

  // Variation of x̃ for given variations of l, r, u_L, u_R (the product rule on
  // eqs. 11–12; the paper's eqs. 25–27 are the special cases it lists).
  auto d_camera = [&](const Eigen::Vector3d& dl, const Eigen::Vector3d& dr,
                      const Eigen::Vector3d& du_l, const Eigen::Vector3d& du_r) {
    const Eigen::Vector3d dp = dr - dl;
    const Eigen::Vector3d dn = du_r.cross(u_L) + u_R.cross(du_l);
    const double dN = dn.dot(urp) + n.dot(du_r.cross(p) + u_R.cross(dp));
    const double dD = 2.0 * n.dot(dn);
    const double dc = (dN - c * dD) / D;
    return Eigen::Vector3d(dl + dc * u_L + c * du_l);
  };
  auto put = [&](int param, const Eigen::Vector3d& d) {
    const int col = column_of[param];
    if (col < 0) return;
    for (int i = 0; i < 3; ++i) J[i * nc + col] += d[i];
  };
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (const FactorPose& f : w.arm) {
    if (column_of[f.param] >= 0) put(f.param, -PointVelocity(f, x_arm));
  }
  for (const FactorPose& f : w.left) {
    if (column_of[f.param] < 0) continue;
    put(f.param, d_camera(PointVelocity(f, l), zero, AngularVelocity(f).cross(u_L), zero));
  }
  for (const FactorPose& f : w.right) {
    if (column_of[f.param] < 0) continue;
    put(f.param, d_camera(zero, PointVelocity(f, rr), zero, AngularVelocity(f).cross(u_R)));
  }
  for (int k = 0; k < dm_l.cols(); ++k)
    if (column_of[left_k_ + k] >= 0) put(left_k_ + k, d_camera(zero, zero, -R_L * dm_l.col(k), zero));
  for (int k = 0; k < dm_r.cols(); ++k)
    if (column_of[right_k_ + k] >= 0) put(right_k_ + k, d_camera(zero, zero, zero, -R_R * dm_r.col(k)));
  return EvalStatus::kOk;
}

}  // namespace autocal::model
