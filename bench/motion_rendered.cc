// The rendered runs graded against their truth, for autocal_bench_motion's
// `outline` and `moves` modes (bench/motion_bench.cc says what each prints).
#include "bench/motion_rendered.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench/board.h"
#include "bench/experiment.h"
#include "config/samples_csv.h"
#include "model/camera.h"
#include "model/loop.h"
#include "sim/motion.h"
#include "sim/render.h"
#include "solver/calibration.h"

namespace autocal::bench {

namespace {

// A rendered run read for grading: its experiment, the true rig on an
// untimed layout (its model and values) whose tip is the rendered ball or,
// without `ball`, a point, and the samples tracked from it (on the
// config's layout).
struct RenderedRun {
  config::Experiment e;
  model::RigLayout untimed;
  model::Rig rig;
  std::unique_ptr<model::LoopModel> loop;
  Eigen::VectorXd v;
  std::vector<model::Sample> tracked;
};

bool LoadRenderedRun(const char* config_path, const std::string& samples_path, bool ball, RenderedRun* r) {
  char* argv[] = {const_cast<char*>(config_path)};
  if (!bench::LoadSimulatedExperiment(1, argv, 0, "default.yaml", &r->e)) return false;
  r->untimed = r->e.simulation()->truth.layout;
  r->untimed.timed = false;
  r->untimed.tip_radius = ball ? r->e.simulation()->recording.tip_radius : 0.0;
  r->rig = model::WithLayout(r->e.simulation()->truth, r->untimed);
  r->loop = std::make_unique<model::LoopModel>(r->untimed);
  r->v = r->rig.params.Values();
  config::InputError error;
  if (!config::ReadSamplesCsv(samples_path, r->e.rig.layout, &r->tracked, &error)) {
    std::fprintf(stderr, "%s\n", error.Format().c_str());
    return false;
  }
  return true;
}

}  // namespace

// A rendered run's settled samples (RUN_DIR/samples.csv, move −1) against
// its truth (RUN_DIR/recording/truth_samples.csv, matched by the nearest
// readings): the error against the ball centre's projection and against its
// outline's centre, and the slope of the error on the outline's shift — the
// share of it the tracker carries.
int Outline(const char* config_path, const std::string& run_dir, const std::string& samples_path) {
  RenderedRun run;  // the centre's projection (a point); ProjectBall below for the ball
  if (!LoadRenderedRun(config_path, samples_path, false, &run)) return 2;
  const double radius = run.e.simulation()->recording.tip_radius;
  const model::Rig& rig = run.rig;
  const model::LoopModel& loop = *run.loop;
  const Eigen::VectorXd& v = run.v;
  const int kl = rig.params.CameraIndex("left", model::kF), kr = rig.params.CameraIndex("right", model::kF);
  std::vector<model::Sample> truths;
  config::InputError error;
  if (!config::ReadSamplesCsv(run_dir + "/recording/truth_samples.csv", run.untimed, &truths, &error)) {
    std::fprintf(stderr, "%s\n", error.Format().c_str());
    return 2;
  }
  const std::vector<model::Sample>& tracked = run.tracked;
  double to_centre = 0, to_outline = 0, to_ball = 0, shift_norm = 0, shift2 = 0, shift_error = 0;
  int n = 0;
  for (const model::Sample& s : tracked) {
    if (s.move >= 0 || truths.empty()) continue;
    const model::Sample* t = &truths[0];
    for (const model::Sample& c : truths)
      if ((c.readings - s.readings).norm() < (t->readings - s.readings).norm()) t = &c;
    const model::Prediction p = loop.Predict(v.data(), t->readings);
    for (int cam = 0; cam < 2; ++cam) {
      const Eigen::Vector3d P = cam ? p.tip_in_right : p.tip_in_left;
      const Eigen::Vector2d centre = cam ? p.uv_right : p.uv_left;
      Eigen::Vector2d outline = centre;
      model::Camera::Project(v.data() + (cam ? kr : kl), model::OutlineCentre(P, radius), &outline);
      const Eigen::Vector2d at = cam ? Eigen::Vector2d(s.u_right, s.v_right) : Eigen::Vector2d(s.u_left, s.v_left);
      Eigen::Vector2d ball = centre;
      model::Camera::ProjectBall(v.data() + (cam ? kr : kl), P, radius, &ball);
      const Eigen::Vector2d error_centre = at - centre, shift = outline - centre;
      to_centre += error_centre.squaredNorm(), to_outline += (at - outline).squaredNorm();
      to_ball += (at - ball).squaredNorm();
      shift_norm += shift.norm(), shift2 += shift.squaredNorm(), shift_error += shift.dot(error_centre), ++n;
    }
  }
  if (n == 0) {
    std::fprintf(stderr, "%s: no settled samples\n", run_dir.c_str());
    return 1;
  }
  std::printf("%s: %d images of settled tips; error RMS %.4f px against the centre's projection, %.4f px against the outline's "
              "centre, %.4f px against the ball's image (ProjectBall); the outline %.4f px outward on average; the "
              "error carries %.2f of it\n",
              run_dir.c_str(), n, std::sqrt(to_centre / n), std::sqrt(to_outline / n), std::sqrt(to_ball / n),
              shift_norm / n, shift_error / shift2);
  return 0;
}


// A rendered run's moving-arm samples against the truth they image: the
// exposure's mean of the ball's image (ProjectBall through the true rig at
// blur_subframes times over the exposure, as the renderer draws it), the
// configurations from the run's plan.csv. Per camera: the error's median and
// RMS, its RMS over sigma, and what the moves share: each move's mean error,
// RMS over the moves (weighted by their samples). Then by the tip's image
// speed: the error's RMS against sigma's, and the error's mean along the
// pointer's image (towards the arm; the direction arm.N.a shortened moves
// the tip); and the error's mean outward from the principal point, by the
// distance from it (what biases radial distortion). SAMPLES: another
// samples CSV of the same recording (default RUN_DIR/samples.csv).
//
// Longer than most: a benchmark's script, its measurements one after
// another, each printing its lines; nothing else calls its parts.
int Moves(const char* config_path, const std::string& run_dir, const std::string& samples_path,
          const std::string& per_sample) {
  RenderedRun run;
  if (!LoadRenderedRun(config_path, samples_path, true, &run)) return 2;
  const sim::RecordingOptions& ro = run.e.simulation()->recording;
  const model::RigLayout& untimed = run.untimed;
  const model::Rig& rig = run.rig;
  const model::LoopModel& loop = *run.loop;
  const Eigen::VectorXd& v = run.v;
  Eigen::VectorXd shorter = v;  // the pointer 2 cm shorter: its image's direction
  shorter[rig.params.LinkIndex("arm", untimed.NumJoints(), "a")] -= 0.02;
  const std::vector<model::Sample>& tracked = run.tracked;
  std::vector<model::Sample> planned;
  config::InputError error;
  if (!config::ReadSamplesCsv(run_dir + "/plan.csv", untimed, &planned, &error)) {
    std::fprintf(stderr, "%s\n", error.Format().c_str());
    return 2;
  }
  std::vector<Eigen::VectorXd> configurations;
  for (const model::Sample& p : planned) configurations.push_back(p.readings);
  const sim::Path path(configurations, ro, untimed.NumJoints());
  const double exposure = ro.exposure > 0 ? ro.exposure : 0.5 / ro.fps;
  const int n_sub = ro.motion_blur ? std::max(1, ro.blur_subframes) : 1;
  auto truth_at = [&](const Eigen::VectorXd& params, double t, int cam) {
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (int k = 0; k < n_sub; ++k) {
      const double ts = t - sim::kClockStart + (n_sub > 1 ? exposure * (k / (n_sub - 1.0) - 0.5) : 0.0);
      const model::Prediction p = loop.Predict(params.data(), path.At(ts, nullptr));
      m += (cam ? p.uv_right : p.uv_left) / n_sub;
    }
    return m;
  };
  constexpr int kBins = 5;  // image speed, 100 px/s wide, the last open
  // A moving frame's anchor: the settled sample nearest in its readings,
  // the nearer end of its move, whose still tip made the template that
  // placed it (tracker/motion.cc, FollowMove's nearer_from: the nearer in
  // time, the same but near the middle of a move). A settled row's t is not
  // kept (config/samples_csv.cc), so not by time.
  std::vector<const model::Sample*> settled;
  for (const model::Sample& s : tracked)
    if (s.move < 0) settled.push_back(&s);
  auto anchor_of = [&](const model::Sample& s) -> const model::Sample* {
    const model::Sample* best = nullptr;
    double nearest = std::numeric_limits<double>::infinity();
    for (const model::Sample* a : settled) {
      const double d = (a->readings - s.readings).squaredNorm();
      if (d < nearest) nearest = d, best = a;
    }
    return best;
  };
  FILE* out = per_sample.empty() ? nullptr : std::fopen(per_sample.c_str(), "w");
  if (out) std::fprintf(out, "camera,move,t,speed,away,du,dv,sigma\n");
  for (int cam = 0; cam < 2; ++cam) {
    std::vector<double> norms;
    double e2 = 0, z2 = 0;
    struct Bin { int n = 0; double e2 = 0, sigma2 = 0, along = 0, ea = 0, aa = 0; } bins[kBins];
    struct Ring { int n = 0; double radial = 0; } rings[4];  // by distance from the principal point, 120 px wide
    constexpr int kFar = 5;  // 5 px wide, the last open
    struct Far { int n = 0; double e2 = 0, along[2] = {0, 0}, along2 = 0, across2 = 0; int n_along[2] = {0, 0}; } far[kFar];
    constexpr int kPhases = 8;
    struct Phase { int n = 0; double sum = 0, sum2 = 0; } phases[2][kPhases];
    const int kc = rig.params.CameraIndex(cam ? "right" : "left", model::kF);
    const Eigen::Vector2d principal(-v[kc + model::kUOff], -v[kc + model::kVOff]);
    std::map<int, std::pair<Eigen::Vector2d, int>> moves;
    for (const model::Sample& s : tracked) {
      if (s.move < 0 || !std::isfinite(s.t)) continue;
      if (out) {
        const model::Sample* a = anchor_of(s);
        const Eigen::Vector2d truth = truth_at(v, s.t, cam);
        const Eigen::Vector2d at = cam ? Eigen::Vector2d(s.u_right, s.v_right) : Eigen::Vector2d(s.u_left, s.v_left);
        const double speed = ((truth_at(v, s.t + 1e-3, cam) - truth_at(v, s.t - 1e-3, cam)) / 2e-3).norm();
        const double away = a ? (truth - (cam ? loop.Predict(v.data(), a->readings).uv_right
                                              : loop.Predict(v.data(), a->readings).uv_left)).norm()
                              : NAN;
        std::fprintf(out, "%s,%d,%.6f,%.3f,%.3f,%.6f,%.6f,%.4f\n", cam ? "right" : "left", s.move, s.t, speed, away,
                     at[0] - truth[0], at[1] - truth[1], s.sigma);
      }
      const Eigen::Vector2d at = cam ? Eigen::Vector2d(s.u_right, s.v_right) : Eigen::Vector2d(s.u_left, s.v_left);
      const Eigen::Vector2d truth = truth_at(v, s.t, cam);
      const Eigen::Vector2d err = at - truth;
      const double speed = ((truth_at(v, s.t + 1e-3, cam) - truth_at(v, s.t - 1e-3, cam)) / 2e-3).norm();
      const Eigen::Vector2d towards_arm = (truth_at(shorter, s.t, cam) - truth).normalized();
      norms.push_back(err.norm()), e2 += err.squaredNorm(), z2 += err.squaredNorm() / (s.sigma * s.sigma);
      auto& m = moves.try_emplace(s.move, Eigen::Vector2d::Zero(), 0).first->second;
      m.first += err, ++m.second;
      Bin& b = bins[std::min(kBins - 1, static_cast<int>(speed / 100))];
      ++b.n, b.e2 += err.squaredNorm() / 2, b.sigma2 += s.sigma * s.sigma, b.along += err.dot(towards_arm);
      if (const model::Sample* a = anchor_of(s)) {
        const model::Prediction pa = loop.Predict(v.data(), a->readings);
        const Eigen::Vector2d anchor_err = (cam ? Eigen::Vector2d(a->u_right, a->v_right)
                                                : Eigen::Vector2d(a->u_left, a->v_left)) -
                                           (cam ? pa.uv_right : pa.uv_left);
        b.ea += err.dot(anchor_err), b.aa += anchor_err.squaredNorm();
        if (speed < 100) {  // the slow frames' error by how far the tip is from its anchor's (template's) place
          const double away = (truth - (cam ? pa.uv_right : pa.uv_left)).norm();
          Far& f = far[std::min(kFar - 1, static_cast<int>(away / 5))];
          ++f.n, f.e2 += err.squaredNorm() / 2;
          // Along the motion, by whether the tip speeds up or slows down.
          const Eigen::Vector2d vel = (truth_at(v, s.t + 1e-3, cam) - truth_at(v, s.t - 1e-3, cam)) / 2e-3;
          const double later = (truth_at(v, s.t + 6e-3, cam) - truth_at(v, s.t + 4e-3, cam)).norm() / 2e-3;
          const double earlier = (truth_at(v, s.t - 4e-3, cam) - truth_at(v, s.t - 6e-3, cam)).norm() / 2e-3;
          if (vel.norm() > 1e-9) {
            const double along = err.dot(vel.normalized()), across = err.dot(Eigen::Vector2d(-vel[1], vel[0]).normalized());
            f.along[later > earlier] += along, f.n_along[later > earlier] += 1, f.across2 += across * across,
                f.along2 += along * along;
          }
        }
      }
      const Eigen::Vector2d out = truth - principal;
      Ring& ring = rings[std::min(3, static_cast<int>(out.norm() / 120))];
      ++ring.n, ring.radial += err.dot(out.normalized());
      if (speed < 100)  // the slow frames' error by the true position's sub-pixel phase, per axis
        for (int axis = 0; axis < 2; ++axis) {
          const double phase = truth[axis] - std::floor(truth[axis]);
          Phase& ph = phases[axis][std::min(kPhases - 1, static_cast<int>(phase * kPhases))];
          ++ph.n, ph.sum += err[axis], ph.sum2 += err[axis] * err[axis];
        }
    }
    if (norms.empty()) {
      std::fprintf(stderr, "%s: no samples of the moving arm\n", samples_path.c_str());
      return 1;
    }
    double shared2 = 0;
    for (const auto& [id, m] : moves) shared2 += (m.first / m.second).squaredNorm() * m.second;
    std::printf("%s camera: %zu samples in %zu moves; error median %.4f px, RMS %.4f px, over sigma %.2f RMS per "
                "coordinate; the moves' mean error RMS %.4f px\n",
                cam ? "right" : "left", norms.size(), moves.size(), Median(norms), std::sqrt(e2 / norms.size()),
                std::sqrt(z2 / (2 * norms.size())), std::sqrt(shared2 / norms.size()));
    for (int k = 0; k < kBins; ++k)
      if (bins[k].n > 0)
        std::printf("  %3d–%-3s px/s: %4d samples; error RMS per coordinate %.4f px against sigma %.4f; along the "
                    "pointer %+.4f px; the anchor's settled error in it: slope %.2f, its share of the error %.2f\n",
                    100 * k, k + 1 < kBins ? std::to_string(100 * (k + 1)).c_str() : "", bins[k].n,
                    std::sqrt(bins[k].e2 / bins[k].n), std::sqrt(bins[k].sigma2 / bins[k].n), bins[k].along / bins[k].n,
                    bins[k].aa > 0 ? bins[k].ea / bins[k].aa : 0.0,
                    bins[k].aa > 0 ? bins[k].ea * bins[k].ea / bins[k].aa / (2 * bins[k].e2) : 0.0);
    std::printf("  under 100 px/s, the error RMS per coordinate by the distance from the anchor's tip:");
    for (int k = 0; k < kFar; ++k)
      if (far[k].n > 0)
        std::printf(" %d–%s px %.4f (%d)", 5 * k, k + 1 < kFar ? std::to_string(5 * (k + 1)).c_str() : "",
                    std::sqrt(far[k].e2 / far[k].n), far[k].n);
    std::printf("\n    along the motion / across it, RMS; the mean along it speeding up, slowing down:");
    for (int k = 0; k < kFar; ++k)
      if (far[k].n > 0)
        std::printf(" %d–%s px %.4f/%.4f, %+.4f, %+.4f", 5 * k, k + 1 < kFar ? std::to_string(5 * (k + 1)).c_str() : "",
                    std::sqrt(far[k].along2 / far[k].n), std::sqrt(far[k].across2 / far[k].n),
                    far[k].n_along[1] ? far[k].along[1] / far[k].n_along[1] : 0.0,
                    far[k].n_along[0] ? far[k].along[0] / far[k].n_along[0] : 0.0);
    std::printf("\n");
    for (int axis = 0; axis < 2; ++axis) {
      std::printf("  under 100 px/s, the error in %c by the true %c's sub-pixel phase (eighths), mean:", "uv"[axis],
                  "uv"[axis]);
      for (const Phase& ph : phases[axis]) std::printf(" %+.4f (%d)", ph.n ? ph.sum / ph.n : 0.0, ph.n);
      std::printf("\n");
    }
    std::printf("  outward from the principal point, mean error:");
    for (int k = 0; k < 4; ++k)
      if (rings[k].n > 0)
        std::printf(" %d–%s px %+.4f (%d)", 120 * k, k < 3 ? std::to_string(120 * (k + 1)).c_str() : "", rings[k].radial / rings[k].n,
                    rings[k].n);
    std::printf("\n");
  }
  if (out) std::fclose(out);
  return 0;
}


}  // namespace autocal::bench
