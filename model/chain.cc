#include "model/chain.h"

#include <cmath>

#include "model/check.h"

namespace autocal::model {

void Chain::AppendLink(const ParameterTable& table, const std::string& chain, int link,
                       Convention convention, int reading, bool inverted) {
  auto index = [&](const char* name) {
    const int i = table.LinkIndex(chain, link, name);
    AUTOCAL_CHECK(i >= 0, chain << "." << link << "." << name << " is not in the table");
    return i;
  };
  std::vector<Elementary> factors;
  factors.push_back({Motion::kRotZ, index("theta_off"), reading});
  if (convention == Convention::kDH) {
    factors.push_back({Motion::kTransZ, index("s")});
    factors.push_back({Motion::kTransX, index("a")});
    factors.push_back({Motion::kRotX, index("alpha")});
  } else {
    factors.push_back({Motion::kTransX, index("a")});
    factors.push_back({Motion::kRotX, index("alpha")});
    factors.push_back({Motion::kRotY, index("beta")});
  }
  if (inverted) {
    for (auto it = factors.rbegin(); it != factors.rend(); ++it) {
      Elementary e = *it;
      e.sign = -1;
      elements_.push_back(e);
    }
  } else {
    elements_.insert(elements_.end(), factors.begin(), factors.end());
  }
}

namespace {

Eigen::Vector3d UnitAxis(Motion m) {
  switch (m) {
    case Motion::kRotZ:
    case Motion::kTransZ:
      return Eigen::Vector3d::UnitZ();
    case Motion::kTransX:
    case Motion::kRotX:
      return Eigen::Vector3d::UnitX();
    case Motion::kRotY:
      return Eigen::Vector3d::UnitY();
  }
  return Eigen::Vector3d::Zero();
}

bool IsRotation(Motion m) {
  return m == Motion::kRotZ || m == Motion::kRotX || m == Motion::kRotY;
}

// Rotation matrix about a coordinate axis, written out (cheaper than AngleAxis).
Eigen::Matrix3d AxisRotation(Motion m, double q) {
  const double c = std::cos(q), s = std::sin(q);
  Eigen::Matrix3d r;
  switch (m) {
    case Motion::kRotZ:
      r << c, -s, 0, s, c, 0, 0, 0, 1;
      break;
    case Motion::kRotX:
      r << 1, 0, 0, 0, c, -s, 0, s, c;
      break;
    default:  // kRotY
      r << c, 0, s, 0, 1, 0, -s, 0, c;
      break;
  }
  return r;
}

}  // namespace

Eigen::Isometry3d Chain::Evaluate(const double* params, const double* readings,
                                  std::vector<FactorPose>* factors) const {
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  if (factors) factors->resize(elements_.size());
  for (size_t k = 0; k < elements_.size(); ++k) {
    const Elementary& e = elements_[k];
    double q = params[e.param];
    if (e.reading >= 0) q += readings[e.reading];
    q *= e.sign;
    const Eigen::Vector3d local = UnitAxis(e.motion);
    if (factors) {
      FactorPose& f = (*factors)[k];
      f.axis = rot * local;
      f.origin = pos;
      f.rotation = IsRotation(e.motion);
      f.sign = e.sign;
      f.param = e.param;
    }
    if (IsRotation(e.motion)) {
      rot = rot * AxisRotation(e.motion, q);
    } else {
      pos += q * (rot * local);
    }
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = rot;
  out.translation() = pos;
  return out;
}

Eigen::Matrix4d LinkMatrix(Convention c, double theta, double s, double a, double alpha,
                           double beta) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  Eigen::Matrix4d m;
  if (c == Convention::kDH) {
    // The textbook D-H matrix (e.g. Paul 1981), written out term by term.
    m << ct, -st * ca, st * sa, a * ct,  //
        st, ct * ca, -ct * sa, a * st,   //
        0, sa, ca, s,                    //
        0, 0, 0, 1;
  } else {
    // Hayati: Rot(z,θ)Trans(x,a)Rot(x,α)Rot(y,β), multiplied out by hand.
    const double cb = std::cos(beta), sb = std::sin(beta);
    m << ct * cb - st * sa * sb, -st * ca, ct * sb + st * sa * cb, a * ct,  //
        st * cb + ct * sa * sb, ct * ca, st * sb - ct * sa * cb, a * st,    //
        -ca * sb, sa, ca * cb, 0,                                          //
        0, 0, 0, 1;
  }
  return m;
}

}  // namespace autocal::model
