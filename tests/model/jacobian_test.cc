// Every analytic Jacobian of the loop residuals (paper eqs. 20–27 and the image
// projection) against central differences, over random rigs of both
// conventions, 1–6 joints, 1-D and 2-D cameras, with and without distortion.
#include <gtest/gtest.h>

#include <random>

#include "model/loop.h"
#include "tests/common/random_rig.h"

namespace autocal::model {
namespace {

constexpr int kRigsPerCase = 150;

// Returns the largest violation ratio |J_a − J_n| / tolerance over all entries.
// Parameters in `fixed` get no column (their entries are not compared).
double WorstRatio(const LoopModel& loop, ResidualKind kind, const Eigen::VectorXd& values,
                  const Sample& sample, std::string* where, double relative = 1e-6,
                  const std::vector<int>& fixed = {}) {
  const int rows = loop.ResidualSize(kind), n = static_cast<int>(values.size());
  std::vector<int> column_of(n);
  for (int i = 0; i < n; ++i) column_of[i] = i;
  for (int i : fixed) column_of[i] = -1;
  Eigen::VectorXd r(rows);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Zero(rows, n);
  EXPECT_EQ(loop.Evaluate(kind, values.data(), sample, r.data(), J.data(), column_of.data(), n),
            EvalStatus::kOk);
  Eigen::MatrixXd numeric(rows, n);
  for (int i = 0; i < n; ++i) {
    // Step 1e-5 relative: truncation error ~h²·|f'''| ≈ 1e-10 relative, rounding
    // ~ε·|f|/h ≈ 1e-11·|f|, both far below the tolerance below.
    const double h = 1e-5 * std::max(1.0, std::abs(values[i]));
    Eigen::VectorXd plus = values, minus = values;
    plus[i] += h;
    minus[i] -= h;
    Eigen::VectorXd rp(rows), rm(rows);
    EXPECT_EQ(loop.Evaluate(kind, plus.data(), sample, rp.data()), EvalStatus::kOk);
    EXPECT_EQ(loop.Evaluate(kind, minus.data(), sample, rm.data()), EvalStatus::kOk);
    numeric.col(i) = (rp - rm) / (2 * h);
  }
  double worst = 0;
  for (int row = 0; row < rows; ++row) {
    // Tolerance 1e-6 of the row's largest entry: four orders above the
    // difference error, while a wrong term (sign, missing factor, wrong frame)
    // is wrong by the size of the entry itself.
    const double tol = relative * std::max(1.0, J.row(row).cwiseAbs().maxCoeff());
    for (int c = 0; c < n; ++c) {
      if (column_of[c] < 0) continue;
      const double ratio = std::abs(J(row, c) - numeric(row, c)) / tol;
      if (ratio > worst) {
        worst = ratio;
        *where = loop.table()[c].name + " row " + std::to_string(row) +
                 " analytic " + std::to_string(J(row, c)) + " numeric " +
                 std::to_string(numeric(row, c));
      }
    }
  }
  return worst;
}

void CheckMany(ResidualKind kind, bool distortion, std::uint64_t seed, double tip_radius = 0, double relative = 1e-6) {
  std::mt19937_64 rng(seed);
  int dh = 0, hayati = 0;
  for (int k = 0; k < kRigsPerCase; ++k) {
    testing::RandomCase c = testing::DrawRandomCase(rng, distortion);
    for (Convention conv : c.rig.layout.arm) (conv == Convention::kDH ? dh : hayati)++;
    if (tip_radius > 0) {
      model::RigLayout ball = c.rig.layout;
      ball.tip_radius = tip_radius;
      c.rig = model::WithLayout(c.rig, ball);
      // Within 45° of both cameras' axes: further out these random lenses
      // fold over (k3·r⁶ of 10⁶ px), where no lens is used.
      const Prediction p = LoopModel(c.rig.layout).Predict(c.rig.params.Values().data(), c.sample.readings);
      if (std::hypot(p.tip_in_left.x(), p.tip_in_left.y()) > -p.tip_in_left.z() ||
          std::hypot(p.tip_in_right.x(), p.tip_in_right.y()) > -p.tip_in_right.z()) {
        --k;
        continue;
      }
    }
    // Every other ball rig with some distortion coefficients fixed: the
    // lens share's derivatives are then taken in the free ones only.
    std::vector<int> fixed;
    if (tip_radius > 0 && k % 2 == 1)
      fixed = {c.rig.params.CameraIndex("left", kP1), c.rig.params.CameraIndex("left", kK3),
               c.rig.params.CameraIndex("right", kK2)};
    const LoopModel loop(c.rig.layout);
    std::string where;
    const double worst = WorstRatio(loop, kind, c.rig.params.Values(), c.sample, &where, relative, fixed);
    ASSERT_LE(worst, 1.0) << "rig " << k << " (" << c.rig.layout.NumJoints() << " joints): " << where;
  }
  EXPECT_GT(dh, 50);  // both conventions were exercised
  EXPECT_GT(hayati, 50);
}

TEST(ModelJacobian, ImageSpaceMatchesCentralDifferences) { CheckMany(ResidualKind::kImage, false, 11); }
TEST(ModelJacobian, ImageSpaceWithDistortionMatchesCentralDifferences) {
  CheckMany(ResidualKind::kImage, true, 12);
}
TEST(ModelJacobian, TaskSpaceMatchesCentralDifferences) { CheckMany(ResidualKind::kTask, false, 13); }
// A ball for a tip (rig.tip_radius, model/camera.h ProjectBall) of radius
// 0.005 (the tip at least 0.3 from the cameras' focal points). The lens's share
// of its image is differentiated by forward differences inside ProjectBall:
// to 10⁻⁴ of the row.
TEST(ModelJacobian, ABallForATipMatchesCentralDifferences) {
  CheckMany(ResidualKind::kImage, false, 14, 0.005, 1e-4);
  CheckMany(ResidualKind::kImage, true, 15, 0.005, 1e-4);
}

// The rig's cameras of every other model (model/camera.h), with lenses of
// their kind: the image residual (a point and a ball for the tip) and the
// task residual, whose lines of sight are then the models' inverses.
// Tips within max_angle of both cameras' axes (the rational's polynomials
// are not used far past its image's corners).
void CheckModel(CameraModel model, const std::vector<double>& lens, double max_angle, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int k = 0; k < 60; ++k) {
    testing::RandomCase c = testing::DrawRandomCase(rng, false);
    RigLayout layout = c.rig.layout;
    layout.left.dimensions = layout.right.dimensions = 2;
    layout.left.model = layout.right.model = model;
    layout.tip_radius = k % 2 ? 0.005 : 0.0;
    Rig rig = WithLayout(c.rig, layout);
    for (const char* camera : {"left", "right"}) {
      const int first = rig.params.CameraIndex(camera, kF);
      for (size_t i = 0; i < lens.size(); ++i) {
        rig.params[first + kK1 + i].value = lens[i] * (1 + 0.2 * U(rng));
        rig.params[first + kK1 + i].free = true;
      }
    }
    const LoopModel loop(rig.layout);
    const Eigen::VectorXd v = rig.params.Values();
    const Prediction p = loop.Predict(v.data(), c.sample.readings);
    auto off_axis = [](const Eigen::Vector3d& x) { return std::atan2(std::hypot(x.x(), x.y()), -x.z()); };
    if (!p.in_front_left || !p.in_front_right || p.tip_in_left.norm() < 0.3 || p.tip_in_right.norm() < 0.3 ||
        off_axis(p.tip_in_left) > max_angle || off_axis(p.tip_in_right) > max_angle) {
      --k;
      continue;
    }
    Sample s = c.sample;
    s.u_left = p.uv_left[0] + 3 * U(rng), s.v_left = p.uv_left[1] + 3 * U(rng);
    s.u_right = p.uv_right[0] + 3 * U(rng), s.v_right = p.uv_right[1] + 3 * U(rng);
    std::string where;
    // The ball's offset from the centre's image by forward differences: to
    // 10⁻⁴ of the row, as the pinhole's.
    const double relative = layout.tip_radius > 0 ? 1e-4 : 1e-6;
    ASSERT_LE(WorstRatio(loop, ResidualKind::kImage, v, s, &where, relative), 1.0)
        << CameraModelNames()(model) << " rig " << k << ", image: " << where;
    ASSERT_LE(WorstRatio(loop, ResidualKind::kTask, v, s, &where), 1.0)
        << CameraModelNames()(model) << " rig " << k << ", task: " << where;
  }
}

TEST(ModelJacobian, EveryCameraModelMatchesCentralDifferences) {
  CheckModel(CameraModel::kRationalOpenCv, {-0.2, 0.05, 0.001, 0.0005, 0.01, 0.05, 0.01, 0.002}, M_PI / 4, 21);
  CheckModel(CameraModel::kEquidistant, {0.02, -0.005, 0.001, -0.0002}, M_PI, 22);
  CheckModel(CameraModel::kDoubleSphere, {-0.2, 0.6}, M_PI, 23);
}

// A sample of another marker (rig.points) goes through that point's own last
// link: its parameters get columns, arm.N's none.
TEST(ModelJacobian, PointsOtherThanTheTipMatchCentralDifferences) {
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int checked = 0;
  for (int k = 0; k < kRigsPerCase; ++k) {
    const testing::RandomCase c = testing::DrawRandomCase(rng, k % 2 == 0);
    RigLayout layout = c.rig.layout;
    layout.points = {"led1", "led2"};
    Rig rig = WithLayout(c.rig, layout);
    const int n = layout.NumJoints();
    for (int point = 1; point <= 2; ++point)
      for (const char* name : {"theta_off", "s", "a"}) {
        const int from = rig.params.LinkIndex("arm", n, name);
        const double base = from >= 0 ? rig.params[from].value : 0.0;
        rig.params[rig.params.LinkIndex("point", point, name)].value = base + 0.05 * U(rng);
      }
    Sample sample = c.sample;
    sample.point = 1 + k % 2;
    const LoopModel loop(layout);
    const Eigen::VectorXd v = rig.params.Values();
    std::vector<double> r(loop.ResidualSize(ResidualKind::kImage));
    if (loop.Evaluate(ResidualKind::kImage, v.data(), sample, r.data()) != EvalStatus::kOk) continue;
    for (ResidualKind kind : {ResidualKind::kImage, ResidualKind::kTask}) {
      std::string where;
      ASSERT_LE(WorstRatio(loop, kind, v, sample, &where), 1.0) << "rig " << k << ": " << where;
    }
    // The point is its own link's origin: arm.N moves it not at all.
    const Eigen::Vector3d tip = loop.Tip(v.data(), sample.readings.data(), nullptr, nullptr, 0, sample.point);
    Eigen::VectorXd moved = v;
    moved[rig.params.LinkIndex("arm", n, "a")] += 0.3;
    EXPECT_LT((loop.Tip(moved.data(), sample.readings.data(), nullptr, nullptr, 0, sample.point) - tip).norm(), 1e-15);
    ++checked;
  }
  EXPECT_GT(checked, kRigsPerCase / 2);
}

// The tips shifted along the pointer (RigLayout::tip_shift): at no shift
// every column is the difference's, the shifts' included; shifted by
// 0.05 image units, the shifts' columns still are (the direction's own turn,
// left out of the others', is second order in the shift). The shift moves
// each image point along the image of the last link toward its joint's
// axis: where the tip goes when that link shortens.
TEST(ModelJacobian, TipShiftsMatchCentralDifferencesAndPointTowardTheWrist) {
  std::mt19937_64 rng(16);
  int checked = 0;
  for (int k = 0; k < kRigsPerCase; ++k) {
    const testing::RandomCase c = testing::DrawRandomCase(rng, k % 2 == 0);
    Rig rig = WithTipShift(c.rig);
    const LoopModel loop(rig.layout);
    const int left = rig.params.Find("left.tip_shift"), right = rig.params.Find("right.tip_shift");
    ASSERT_GE(left, 0);
    ASSERT_GE(right, 0);
    Eigen::VectorXd v = rig.params.Values();
    std::string where;
    ASSERT_LE(WorstRatio(loop, ResidualKind::kImage, v, c.sample, &where), 1.0) << "rig " << k << ": " << where;
    v[left] = 0.05, v[right] = -0.05;
    std::vector<int> others;
    for (int i = 0; i < v.size(); ++i)
      if (i != left && i != right) others.push_back(i);
    ASSERT_LE(WorstRatio(loop, ResidualKind::kImage, v, c.sample, &where, 1e-6, others), 1.0)
        << "rig " << k << ": " << where;

    // The last link 10⁻⁴ shorter (its lengths scaled) moves the unshifted
    // tip's image toward the wrist: the shift's direction.
    Eigen::VectorXd none = v, shorter = v;
    none[left] = none[right] = 0, shorter[left] = shorter[right] = 0;
    const int n = rig.layout.NumJoints();
    for (const char* name : {"s", "a"})
      if (const int i = rig.params.LinkIndex("arm", n, name); i >= 0) shorter[i] *= 1 - 1e-4;
    const Prediction at = loop.Predict(none.data(), c.sample.readings);
    const Prediction toward = loop.Predict(shorter.data(), c.sample.readings);
    const Prediction shifted = loop.Predict(v.data(), c.sample.readings);
    if (!at.in_front_left || !at.in_front_right) continue;
    for (int cam = 0; cam < 2; ++cam) {
      Eigen::Vector2d step = (cam == 0 ? toward.uv_left - at.uv_left : toward.uv_right - at.uv_right);
      const Eigen::Vector2d moved = (cam == 0 ? shifted.uv_left - at.uv_left : shifted.uv_right - at.uv_right);
      // A one-dimensional camera measures u alone: its shift is ±1 along it.
      if ((cam == 0 ? rig.layout.left : rig.layout.right).dimensions == 1) step[1] = 0;
      if (step.norm() < 1e-9) continue;
      EXPECT_NEAR(moved.norm(), 0.05, 1e-9) << "rig " << k;  // the image coordinates are up to 10⁴
      EXPECT_GT(moved.normalized().dot(step.normalized()) * (cam == 0 ? 1 : -1), 1 - 1e-4) << "rig " << k;
    }
    ++checked;
  }
  EXPECT_GT(checked, kRigsPerCase / 2);
}

// A sample from the moving arm: each camera takes its readings
// from the joint log at t + its time offset + its drift · (t − t_0), and the
// offsets' columns are the tip's image velocity, the drifts' that times
// t − t_0. Random rigs, a curved log around the sample starting at 100 s (so
// that t − t_0 is not t), both offsets and drifts apart and a weight.
TEST(ModelJacobian, TimedSamplesMatchCentralDifferences) {
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int checked = 0;
  for (int k = 0; k < kRigsPerCase; ++k) {
    const testing::RandomCase c = testing::DrawRandomCase(rng, k % 2 == 0);
    RigLayout layout = c.rig.layout;
    layout.timed = true;
    Rig rig = WithLayout(c.rig, layout);
    rig.params[rig.params.Find("left.time_offset")].value = 0.013;
    rig.params[rig.params.Find("right.time_offset")].value = -0.021;
    rig.params[rig.params.Find("left.time_drift")].value = 2e-4;
    rig.params[rig.params.Find("right.time_drift")].value = -3e-4;
    // 100 Hz log of a smooth motion through the sample's readings at 100.5 s;
    // the log's times land between its rows, away from the knots.
    const int nr = layout.NumReadings();
    const Eigen::VectorXd vel = 0.5 * Eigen::VectorXd::NullaryExpr(nr, [&] { return U(rng); });
    const Eigen::VectorXd acc = 2.0 * Eigen::VectorXd::NullaryExpr(nr, [&] { return U(rng); });
    std::vector<double> times;
    std::vector<Eigen::VectorXd> rows;
    for (int i = 0; i <= 100; ++i) {
      const double t = 0.01 * i, d = t - 0.5;
      times.push_back(100 + t);
      rows.push_back(c.sample.readings + d * vel + (0.5 * d * d) * acc +
                     0.05 * std::sin(7 * t) * Eigen::VectorXd::Ones(nr));
    }
    Sample sample = c.sample;
    sample.log = std::make_shared<JointTrajectory>(times, rows);
    sample.t = 100.5053;
    sample.weight = 0.7;
    const LoopModel loop(layout);
    const Eigen::VectorXd v = rig.params.Values();
    std::vector<double> r(loop.ResidualSize(ResidualKind::kImage));
    if (loop.Evaluate(ResidualKind::kImage, v.data(), sample, r.data()) != EvalStatus::kOk) continue;
    std::string where;
    ASSERT_LE(WorstRatio(loop, ResidualKind::kImage, v, sample, &where), 1.0) << "rig " << k << ": " << where;
    ++checked;
  }
  EXPECT_GT(checked, kRigsPerCase / 2);
}

// The weight scales residual and Jacobian; an untimed layout ignores a log.
TEST(ModelJacobian, WeightScalesRowsAndUntimedLayoutsIgnoreTheLog) {
  std::mt19937_64 rng(16);
  const testing::RandomCase c = testing::DrawRandomCase(rng, false);
  const LoopModel loop(c.rig.layout);
  const Eigen::VectorXd v = c.rig.params.Values();
  const int m = loop.ResidualSize(ResidualKind::kImage), n = static_cast<int>(v.size());
  std::vector<int> column_of(n);
  for (int i = 0; i < n; ++i) column_of[i] = i;
  Eigen::VectorXd r1(m), r2(m);
  Eigen::MatrixXd J1(n, m), J2(n, m);  // row-major m × n in column-major storage
  Sample weighted = c.sample;
  weighted.weight = 2.5;
  weighted.t = 0.1;
  weighted.log = std::make_shared<JointTrajectory>(std::vector<double>{0.0, 1.0},
                                                   std::vector<Eigen::VectorXd>{c.sample.readings * 0.0,
                                                                                c.sample.readings * 2.0});
  ASSERT_EQ(loop.Evaluate(ResidualKind::kImage, v.data(), c.sample, r1.data(), J1.data(), column_of.data(), n),
            EvalStatus::kOk);
  ASSERT_EQ(loop.Evaluate(ResidualKind::kImage, v.data(), weighted, r2.data(), J2.data(), column_of.data(), n),
            EvalStatus::kOk);
  EXPECT_LT((r2 - 2.5 * r1).norm(), 1e-12 * r1.norm() + 1e-300);
  EXPECT_LT((J2 - 2.5 * J1).norm(), 1e-12 * J1.norm());
}

// A log through a quadratic is reproduced exactly (Catmull-Rom tangents are
// exact for it on even spacing, away from the ends' one-sided tangents), with
// its velocity; a sine at 200 Hz to 1e-5 (O(h³)); outside the log its ends
// are held.
TEST(JointTrajectory, InterpolatesSmoothlyBetweenRows) {
  std::vector<double> times;
  std::vector<Eigen::VectorXd> quad, sine;
  for (int i = 0; i <= 200; ++i) {
    const double t = 1.0 + 0.005 * i;
    times.push_back(t);
    quad.push_back(Eigen::Vector2d(0.3 + 0.2 * t - 1.5 * t * t, -t));
    sine.push_back(Eigen::Vector2d(std::sin(3 * t), std::cos(2 * t)));
  }
  const JointTrajectory q(times, quad), s(times, sine);
  Eigen::VectorXd x, xd;
  double worst_q = 0, worst_qd = 0, worst_s = 0, worst_sd = 0;
  for (double t = 1.0103; t < 1.989; t += 0.00173) {
    q.At(t, &x, &xd);
    worst_q = std::max(worst_q, std::abs(x[0] - (0.3 + 0.2 * t - 1.5 * t * t)) + std::abs(x[1] + t));
    worst_qd = std::max(worst_qd, std::abs(xd[0] - (0.2 - 3.0 * t)) + std::abs(xd[1] + 1));
    s.At(t, &x, &xd);
    worst_s = std::max(worst_s, std::abs(x[0] - std::sin(3 * t)) + std::abs(x[1] - std::cos(2 * t)));
    worst_sd = std::max(worst_sd, std::abs(xd[0] - 3 * std::cos(3 * t)) + std::abs(xd[1] + 2 * std::sin(2 * t)));
  }
  EXPECT_LT(worst_q, 1e-12);
  EXPECT_LT(worst_qd, 1e-10);
  EXPECT_LT(worst_s, 1e-5);
  EXPECT_LT(worst_sd, 1e-2);
  q.At(times[57], &x);  // through every row
  EXPECT_LT((x - quad[57]).norm(), 1e-15);
  q.At(0.5, &x, &xd);
  EXPECT_EQ(x, quad.front());
  EXPECT_EQ(xd.norm(), 0.0);
  q.At(9.0, &x, &xd);
  EXPECT_EQ(x, quad.back());
  EXPECT_EQ(xd.norm(), 0.0);
}

// Columns of fixed parameters are not written, and the others land where the
// column map says, whatever the order.
TEST(ModelJacobian, ColumnMapSelectsAndOrdersColumns) {
  std::mt19937_64 rng(5);
  const testing::RandomCase c = testing::DrawRandomCase(rng, true);
  const LoopModel loop(c.rig.layout);
  const Eigen::VectorXd v = c.rig.params.Values();
  const int n = static_cast<int>(v.size()), rows = loop.ResidualSize(ResidualKind::kImage);
  std::vector<int> all(n), some(n, -1);
  for (int i = 0; i < n; ++i) all[i] = i;
  some[3] = 1;
  some[n - 1] = 0;  // reversed order, two columns
  Eigen::VectorXd r(rows);
  std::vector<double> full(rows * n), part(rows * 2);
  loop.Evaluate(ResidualKind::kImage, v.data(), c.sample, r.data(), full.data(), all.data(), n);
  loop.Evaluate(ResidualKind::kImage, v.data(), c.sample, r.data(), part.data(), some.data(), 2);
  for (int row = 0; row < rows; ++row) {
    EXPECT_EQ(part[row * 2 + 1], full[row * n + 3]);
    EXPECT_EQ(part[row * 2 + 0], full[row * n + n - 1]);
  }
}

}  // namespace
}  // namespace autocal::model
