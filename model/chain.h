// Kinematic chains as sequences of elementary motions, with the partial
// velocities of paper §3 (eqs. 20–22) for every parameter.
//
// A D-H link is Rot(z,θ) Trans(z,s) Trans(x,a) Rot(x,α); a Hayati link is
// Rot(z,θ) Trans(x,a) Rot(x,α) Rot(y,β). Each factor is one elementary motion
// exp(q·ξ) about or along a unit axis of the frame it starts from. An inverted
// link (A⁻¹, used for the right camera, eq. 5) is the same factors in reverse
// order with q negated. Varying the q of one factor moves everything after it
// rigidly: a rotation with angular velocity w about the axis through o, a
// translation with velocity w, where w and o are the factor's axis and origin in
// the chain's root frame. That is the paper's vector form of the Jacobian
// (z_{j-1} × b_j for θ, z_{j-1} for s, x_j for a, x_j × b_{j+1} for α), for
// chains of any length, both conventions and inverted links alike.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "model/rig.h"

namespace autocal::model {

enum class Motion { kRotZ, kTransZ, kTransX, kRotX, kRotY };

struct Elementary {
  Motion motion;
  int param;         // index into the full parameter vector
  int reading = -1;  // index into the sample's readings, -1 when none
  double sign = 1;   // −1 inside an inverted link
};

// Where a factor sits once the chain is evaluated, in the root frame.
struct FactorPose {
  Eigen::Vector3d axis;    // unit axis, root frame
  Eigen::Vector3d origin;  // origin of the frame the factor starts from
  bool rotation;
  double sign;
  int param;
};

// Memo of cos/sin per factor: within one pass over the samples the factors
// without a reading have the same angle in every sample, so their sin/cos are
// computed once. Keep one per chain and thread.
struct TrigCache {
  std::vector<double> q, c, s;
};

class Chain {
 public:
  // Appends the factors of one link (parameters looked up in `table`).
  void AppendLink(const ParameterTable& table, const std::string& chain, int link,
                  Convention convention, int reading, bool inverted);

  // root_from_end for the given full parameter vector and readings. When
  // `factors` is not null it receives every factor's pose in the root frame.
  Eigen::Isometry3d Evaluate(const double* params, const double* readings,
                             std::vector<FactorPose>* factors = nullptr,
                             TrigCache* cache = nullptr) const;

  const std::vector<Elementary>& elements() const { return elements_; }

 private:
  std::vector<Elementary> elements_;
};

// Linear velocity of a point x (root frame) when the factor's parameter grows by
// one unit; angular velocity of everything after the factor is axis·sign for a
// rotation, zero for a translation.
inline Eigen::Vector3d PointVelocity(const FactorPose& f, const Eigen::Vector3d& x) {
  return f.rotation ? Eigen::Vector3d(f.sign * f.axis.cross(x - f.origin))
                    : Eigen::Vector3d(f.sign * f.axis);
}
inline Eigen::Vector3d AngularVelocity(const FactorPose& f) {
  return f.rotation ? Eigen::Vector3d(f.sign * f.axis) : Eigen::Vector3d::Zero();
}

// The closed-form 4×4 link matrix (the independent formulation used in tests and
// for exports): D-H or Hayati with θ already including the reading.
Eigen::Matrix4d LinkMatrix(Convention c, double theta, double s, double a, double alpha,
                           double beta);

}  // namespace autocal::model
