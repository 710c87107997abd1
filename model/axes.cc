#include "model/axes.h"

#include <cmath>

#include <Eigen/Geometry>

#include "model/chain.h"
#include "base/check.h"

namespace autocal::model {

namespace {

// A frame in the base: origin and the columns x, y, z.
struct Frame {
  Eigen::Vector3d origin;
  Eigen::Matrix3d rot;
  Eigen::Vector3d x() const { return rot.col(0); }
  Eigen::Vector3d z() const { return rot.col(2); }
};

// Signed angle from unit vector a to unit vector b about unit axis n (a, b ⊥ n).
double AngleAbout(const Eigen::Vector3d& n, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(n.dot(a.cross(b)), a.dot(b));
}

// The next frame is always built from the link's values (frame·A), never taken
// from the geometry directly, so rounding cannot make the chain disagree with
// the frames it was derived from.
Frame Advance(const Frame& f, const LinkValues& v) {
  const Eigen::Matrix4d a = LinkMatrix(v.convention, v.theta_off, v.s, v.a, v.alpha, v.beta);
  Frame out;
  out.rot = f.rot * a.block<3, 3>(0, 0);
  out.origin = f.origin + f.rot * a.block<3, 1>(0, 3);
  return out;
}

LinkValues DHLink(const Frame& f, const AxisLine& next) {
  const Eigen::Vector3d z = f.z(), d = next.direction;
  Eigen::Vector3d n = z.cross(d);
  n.normalize();
  // The feet of the common normal: o + t·z on the old axis, p + u·d on the new.
  const Eigen::Vector3d w = f.origin - next.point;
  const double b = z.dot(d), dz = z.dot(w), dd = d.dot(w), den = 1 - b * b;
  const double t = (b * dd - dz) / den;
  const Eigen::Vector3d foot_old = f.origin + t * z;
  const Eigen::Vector3d foot_new = next.point + ((dd - b * dz) / den) * d;
  // x along the common normal, from the old axis to the new; for crossing
  // axes (a = 0) the direction z × d.
  const double along = (foot_new - foot_old).dot(n);
  const Eigen::Vector3d x = along < 0 ? Eigen::Vector3d(-n) : n;
  LinkValues v;
  v.convention = Convention::kDH;
  v.theta_off = AngleAbout(z, f.x(), x);
  v.s = t;
  v.a = std::abs(along);
  v.alpha = AngleAbout(x, z, d);
  return v;
}

LinkValues HayatiLink(const Frame& f, const AxisLine& next) {
  const Eigen::Vector3d z = f.z(), d = next.direction;
  // Where the new axis meets the plane normal to z through the old origin.
  const double u = (f.origin - next.point).dot(z) / d.dot(z);
  const Eigen::Vector3d offset = next.point + u * d - f.origin;  // ⊥ z
  LinkValues v;
  v.convention = Convention::kHayati;
  v.a = offset.norm();
  Eigen::Vector3d x = f.x();
  if (v.a > 1e-12) {
    x = offset / v.a;
    v.theta_off = AngleAbout(z, f.x(), x);
  } else {
    v.a = offset.dot(x);  // the axes meet at the origin: keep x
  }
  // Rot(x,α)·Rot(y,β) takes z to d: in the frame (x, z × x, z),
  // d = (sin β, −sin α cos β, cos α cos β).
  const Eigen::Vector3d y = z.cross(x);
  const double dx = d.dot(x), dy = d.dot(y), dzz = d.dot(z);
  v.beta = std::atan2(dx, std::hypot(dy, dzz));
  v.alpha = std::atan2(-dy, dzz);
  return v;
}

}  // namespace

std::vector<LinkValues> LinksFromAxes(const std::vector<AxisLine>& joints, const Eigen::Vector3d& tip,
                                      double parallel_tolerance) {
  Frame f{Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()};
  std::vector<LinkValues> links;
  for (const AxisLine& joint : joints) {
    AUTOCAL_CHECK(std::abs(joint.direction.norm() - 1) < 1e-9, "joint axes are unit vectors");
    const double angle = std::atan2(f.z().cross(joint.direction).norm(), std::abs(f.z().dot(joint.direction)));
    const LinkValues v = angle < parallel_tolerance ? HayatiLink(f, joint) : DHLink(f, joint);
    links.push_back(v);
    f = Advance(f, v);
  }
  // The tip: P = Rot(z,θ)·(a, 0, s) in the last joint's frame.
  const Eigen::Vector3d p = f.rot.transpose() * (tip - f.origin);
  LinkValues last;
  last.a = std::hypot(p.x(), p.y());
  last.theta_off = last.a > 1e-12 ? std::atan2(p.y(), p.x()) : 0.0;
  last.s = p.z();
  links.push_back(last);
  return links;
}

}  // namespace autocal::model
