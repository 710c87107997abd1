// The tracker on a simulated recording generated here, graded against the
// recording's truth (truth_samples.csv): every configuration whose tip both
// cameras see gives a sample, none whose tip is hidden does, and the image
// coordinates are within the accuracy docs/TRACKER.md states.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/experiment.h"
#include "plan/planner.h"
#include "sim/recording.h"
#include "tracker/tracker.h"

namespace autocal::tracker {
namespace {

namespace fs = std::filesystem;

struct Grade {
  int visible = 0, found = 0, from_hidden = 0;
  int moving = 0;  // examined frames whose tip-shaped blobs were all away from the still tip
  int crowded = 0;  // examined frames with more than one tip-shaped blob
  double median = 0, p99 = 0, worst = 0;
  double lens_blur[2] = {-1, -1};    // left, right: as the tracker measured it
  bool soft = false;  // tracker::SoftLens of the blur measured
  int first_found = -1;               // tracked twice: the first pass's found (the grade is the second's)
};

// A sample config changed by `edit`, rendered at its configurations (planned
// ones when it has data.simulate.plan), tracked with its tracker: options
// and graded against its truth. With `twice`, tracked again starting from
// the lens as the first pass showed it (TrackHooks::start_left, start_right),
// and the second pass graded.
Grade TrackRecording(const std::string& config, const std::string& name,
                     const std::function<void(std::string*)>& edit, bool twice = false) {
  std::ifstream in(std::string(AUTOCAL_SOURCE_DIR) + "/samples/" + config);
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  edit(&yaml);
  const fs::path dir = fs::temp_directory_path() / ("autocal_track_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "config.yaml") << yaml;
  Grade g;
  config::Experiment e;
  config::InputError error;
  EXPECT_TRUE(config::LoadExperiment((dir / "config.yaml").string(), &e, &error)) << error.Format();
  if (!e.simulation()) return g;
  std::vector<Eigen::VectorXd> configurations = e.simulation()->configurations;
  if (e.simulation()->planned) {
    const plan::Plan plan = plan::PlanConfigurations(e.rig, e.plan);
    EXPECT_TRUE(plan.summary.ok) << plan.summary.message;
    configurations = plan.configurations;
  }
  sim::RecordingSummary summary;
  std::string err;
  EXPECT_TRUE(sim::WriteRecording(e.simulation()->truth, configurations, e.simulation()->recording, dir.string(),
                                  &summary, &err)) << err;
  const RecordingFiles files = RecordingFiles::InFolder(dir.string());
  TrackResult result;
  EXPECT_TRUE(Track(files, e.rig, e.tracker, &result, &err)) << err;
  auto matched = [&](const sim::SettledConfiguration& truth) {
    const TrackedSample* match = nullptr;
    for (const auto& s : result.samples)
      if (s.t >= truth.t_begin - 0.05 && s.t <= truth.t_end + 0.05) match = &s;
    return match;
  };
  if (twice) {
    g.first_found = 0;
    for (const sim::SettledConfiguration& truth : summary.settled)
      g.first_found += truth.visible_left && truth.visible_right && matched(truth);
    TrackHooks again;
    again.start_left = result.stats.left.lens, again.start_right = result.stats.right.lens;
    EXPECT_TRUE(Track(files, e.rig, e.tracker, &result, &err, again)) << err;
  }
  EXPECT_EQ(result.stats.settled, static_cast<int>(configurations.size()));
  for (const CameraStats* c : {&result.stats.left, &result.stats.right})
    g.moving += c->verdicts[static_cast<int>(Verdict::kMoving)], g.crowded += c->crowded;
  g.lens_blur[0] = result.stats.left.lens.blur, g.lens_blur[1] = result.stats.right.lens.blur;
  g.soft = SoftLens(g.lens_blur[0], g.lens_blur[1]);
  std::vector<double> errors;
  for (const sim::SettledConfiguration& truth : summary.settled) {
    const TrackedSample* match = matched(truth);
    if (!(truth.visible_left && truth.visible_right)) {
      g.from_hidden += match != nullptr;
      // Each test bounds from_hidden; this says which.
      if (match)
        std::printf("  a sample from configuration %d, whose tip is hidden%s%s; its error %.3f px left, %.3f px right\n",
                    truth.index, truth.visible_left ? "" : " in the left image",
                    truth.visible_right ? "" : " in the right image",
                    std::hypot(match->sample.u_left - truth.uv_left[0], match->sample.v_left - truth.uv_left[1]),
                    std::hypot(match->sample.u_right - truth.uv_right[0], match->sample.v_right - truth.uv_right[1]));
      continue;
    }
    ++g.visible;
    if (!match) continue;
    ++g.found;
    errors.push_back(std::hypot(match->sample.u_left - truth.uv_left[0], match->sample.v_left - truth.uv_left[1]));
    errors.push_back(std::hypot(match->sample.u_right - truth.uv_right[0], match->sample.v_right - truth.uv_right[1]));
  }
  if (!errors.empty()) {
    std::sort(errors.begin(), errors.end());
    g.median = errors[errors.size() / 2];
    g.p99 = errors[static_cast<size_t>(std::ceil(0.99 * errors.size())) - 1];
    g.worst = errors.back();
  }
  std::printf("tracker (%s): %d of %d visible configurations, %d from hidden ones; tip error median %.3f px, "
              "99th percentile %.3f px, max %.3f px; %d frames with only a moving blob\n",
              name.c_str(), g.found, g.visible, g.from_hidden, g.median, g.p99, g.worst, g.moving);
  for (const auto& d : result.stats.dropped) std::printf("  dropped %s\n", d.detail.c_str());
  fs::remove_all(dir);
  return g;
}

// samples/default.yaml, shortened to 12 planned configurations (two head
// poses) and changed by `edit`.
// These recordings' plans, and the bounds below, were measured with the tip
// a point in the model (rig.tip_radius 0). The planner's draws depend on the
// predicted images: the ball's moves them by hundredths of a pixel, and 12
// other configurations come out (one of them a tip the tracker misses). The
// tracker is graded against the rendered truth either way.
void AsPointTip(std::string* yaml) {
  const size_t at = yaml->find("\n  tip_radius:");
  if (at != std::string::npos) yaml->erase(at, yaml->find('\n', at + 1) - at);
}

Grade TrackDefaultRecording(const std::string& name, const std::function<void(std::string*)>& edit,
                            bool twice = false) {
  return TrackRecording("default.yaml", name, [&](std::string* yaml) {
    AsPointTip(yaml);
    yaml->replace(yaml->find("\n  count: 60\n"), 13, "\n  count: 12\n");
    edit(yaml);
  }, twice);
}

TEST(TrackerDefaultRecording, FindsEveryVisibleTipAndNoHiddenOne) {
  const Grade g = TrackDefaultRecording("default", [](std::string*) {});
  ASSERT_GE(g.visible, 6);
  EXPECT_GE(g.found, std::ceil(0.99 * g.visible));
  EXPECT_EQ(g.from_hidden, 0);
  EXPECT_LE(g.median, 0.1);
  EXPECT_LE(g.p99, 0.5);
  for (const double blur : g.lens_blur) {  // measured, and sharp
    EXPECT_GE(blur, 0);
    EXPECT_LT(blur, kSharpLensBlur);
  }
  EXPECT_FALSE(g.soft);
  EXPECT_EQ(SoftLensNote(g.lens_blur[0], g.lens_blur[1], false), "");
}

// Fixed cameras (samples/fixed_cameras.yaml, 30 of its random
// configurations): one still segment for the whole recording, whose settled
// frames (about 14 per configuration) would overflow max_buffered_frames
// (300) while they waited for a background learned from all of it. It is
// learned from the segment's start instead. Before, the frames beyond the
// buffer were dropped: 16 samples of the 150-configuration recording's 113
// visible configurations, 114 now (`autocal simulate samples/fixed_cameras.yaml`,
// then `track`).
TEST(TrackerFixedCameras, OneLongSegmentsFramesDoNotOverflowTheBuffer) {
  const Grade g = TrackRecording("fixed_cameras.yaml", "fixed", [](std::string* yaml) {
    yaml->replace(yaml->find("      count: 150\n"), 17, "      count: 30\n");
  });
  ASSERT_GE(g.visible, 20);
  EXPECT_GE(g.found, std::ceil(0.95 * g.visible));
  EXPECT_EQ(g.from_hidden, 0);
  EXPECT_LE(g.median, 0.1);
  EXPECT_LE(g.p99, 0.5);
}

// Another rig: samples/ur5_head.yaml, a UR5-like arm at random configurations
// over its whole joint range, in front of a head that looks along the base's
// −y (the room is textured every way). Many tips are hidden or partly covered
// by a link: none of those may give a sample.
TEST(TrackerUr5Recording, NoSampleFromAHiddenOrPartlyCoveredTip) {
  const Grade g = TrackRecording("ur5_head.yaml", "ur5", [](std::string*) {});
  ASSERT_GE(g.visible, 10);
  EXPECT_GE(g.found, std::ceil(0.9 * g.visible));
  EXPECT_EQ(g.from_hidden, 0);
  EXPECT_LE(g.median, 0.1);
  EXPECT_LE(g.p99, 0.5);
}

// A sample whose plan: section plans 60 configurations, 20 of them.
void TwentyPlanned(std::string* yaml) { yaml->replace(yaml->find("\n  count: 60\n"), 13, "\n  count: 20\n"); }

// The wide head (samples/fisheye_head.yaml, 20 of its planned
// configurations): two 185° fisheye lenses close to the arm, the tip seen
// out to the image circle's rim, squashed there along the radius up to 1.6
// times. Its outline and disc fitted in the frame in which the lens images
// it round (tracker/detect.cc), 19 of the 19 visible configurations give a
// sample, 0.012 px from the truth at the median, 0.15 px at most (with the
// frame from the blob's moments and the touched disc a circle: 0.051 px;
// with the disc's fit alone, 16 of 19). One configuration whose tip a
// link's edge hides in part by the truth gives one too: the links pass
// within a few tip radii of these lenses (the default recording's tips
// give none).
TEST(TrackerFisheyeRecording, TracksTheTipOutToTheRim) {
  const Grade g = TrackRecording("fisheye_head.yaml", "fisheye", TwentyPlanned);
  ASSERT_GE(g.visible, 15);
  EXPECT_GE(g.found, std::ceil(0.9 * g.visible));
  EXPECT_LE(g.from_hidden, 1);
  EXPECT_LE(g.median, 0.03);
  EXPECT_LE(g.p99, 0.5);
}

// The wide rational head (samples/rational_head.yaml, 20 of its planned
// configurations): OpenCV's rational model, about 100° by 80° across,
// whose barrel keeps the tip nearly round to the corners. 20 of 20 give a
// sample, 0.016 px from the truth at the median, 0.22 px at most; of all
// 60, 60 give one (0.016 px; fitted as a circle in the image: 59, 0.017 px,
// 0.41 px at most).
TEST(TrackerRationalRecording, TracksTheTipThroughAWideRationalLens) {
  const Grade g = TrackRecording("rational_head.yaml", "rational", TwentyPlanned);
  ASSERT_GE(g.visible, 15);
  EXPECT_GE(g.found, std::ceil(0.9 * g.visible));
  EXPECT_EQ(g.from_hidden, 0);
  EXPECT_LE(g.median, 0.03);
  EXPECT_LE(g.p99, 0.4);
}

// A soft lens: the default recording rendered through a Gaussian
// point-spread of σ 1 px (recording.defocus). The tip's own halo then
// reaches the ring that looks for what touches it: fitted as through a
// sharp lens, nearly every tip read as in front of a surface and its disc
// was fitted against its own halo: here 0.140 px from the truth at the
// median, 0.34 px at most. With the blur each camera's tips show (EdgeBlur,
// σ measured 1.02 px) the ring starts beyond the halo and the disc is
// fitted through the blur: 0.037 px, 0.20 px at most. The tracker says the
// lens is soft, so that a run fits the tips' shift along the pointer, or
// cautions that the pointer's length may hold a bias its std do not; the
// sharp default recording (TrackerDefaultRecording) gets neither.
TEST(TrackerSoftRecording, TracksTheTipThroughADefocusedLens) {
  const Grade g = TrackDefaultRecording("soft", [](std::string* yaml) {
    const std::string noise = "      sensor_noise: 1.0";
    yaml->replace(yaml->find(noise), noise.size(), noise + "\n      defocus: 1.0");
  });
  ASSERT_GE(g.visible, 6);
  EXPECT_GE(g.found, std::ceil(0.95 * g.visible));
  EXPECT_EQ(g.from_hidden, 0);
  EXPECT_LE(g.median, 0.05);
  EXPECT_LE(g.p99, 0.5);
  for (const double blur : g.lens_blur) EXPECT_NEAR(blur, 1.0, 0.2);
  EXPECT_TRUE(g.soft);
  const std::string fitted = SoftLensNote(g.lens_blur[0], g.lens_blur[1], true);
  const std::string caution = SoftLensNote(g.lens_blur[0], g.lens_blur[1], false);
  EXPECT_NE(fitted.find("both cameras' lenses are soft"), std::string::npos) << fitted;
  EXPECT_NE(fitted.find("left.tip_shift"), std::string::npos) << fitted;
  EXPECT_NE(caution.find("pointer's length"), std::string::npos) << caution;
  EXPECT_NE(caution.find("solver.tip_shift: true"), std::string::npos) << caution;
}

// A lens that loses 35 % of the light at its corners (recording.vignetting).
// A camera learns the fall-off from its tips' peaks from the 30th on: the
// tips it met before, dimmed in a corner below the bright threshold, were
// missed. Tracked again from the start knowing the lens (what `run` does
// when the first pass showed one and dropped configurations), they are
// found: 9 of these 12 configurations against 8 (the left camera's others
// lose the tip's outline in the dim corner, too few frames with a tip).
TEST(TrackerDimCorners, ASecondPassThatKnowsTheFallOffFindsTheFirstTips) {
  const Grade g = TrackDefaultRecording("dim", [](std::string* yaml) {
    const std::string noise = "      sensor_noise: 1.0";
    yaml->replace(yaml->find(noise), noise.size(), noise + "\n      vignetting: 0.35");
  }, true);
  ASSERT_GE(g.visible, 6);
  std::printf("  %d of %d found by the first pass\n", g.first_found, g.visible);
  EXPECT_GT(g.found, g.first_found);
  EXPECT_GE(g.found, std::ceil(0.75 * g.visible));
  EXPECT_EQ(g.from_hidden, 0);
  EXPECT_LE(g.p99, 0.5);
}

// The harder recording: a bright ball of the tip's size moving through the
// view (it looks like a tip wherever it is seen: only its motion tells it
// apart), three times the sensor noise, MJPG.
TEST(TrackerHardRecording, DistractorAndNoise) {
  const Grade g = TrackDefaultRecording("hard", [](std::string* yaml) {
    const std::string noise = "      sensor_noise: 1.0";
    yaml->replace(yaml->find(noise), noise.size(),
                  "      sensor_noise: 3.0\n      distractor: true\n      distractor_radius: 0.008");
  });
  ASSERT_GE(g.visible, 6);
  EXPECT_GT(g.crowded, 10);  // the ball did look like a tip in settled frames
  std::printf("  %d settled frames held the ball as a second tip-shaped blob\n", g.crowded);
  EXPECT_GE(g.found, std::ceil(0.95 * g.visible));
  EXPECT_EQ(g.from_hidden, 0);
  EXPECT_LE(g.median, 0.1);
  EXPECT_LE(g.p99, 0.5);
}

// Frames of the moving arm (tracker.motion): the default
// recording shortened to 12 planned configurations, rendered with a smooth
// blur (9 sub-frames over the half-frame exposure), tracked with motion
// samples on. Each motion sample is graded against the truth at its frame
// time: the exposure's mean projection of the true tip, as the renderer
// draws it.
struct MotionGrade {
  int settled = 0, moving = 0, frames = 0, blurred = 0;
  double median = NAN, p99 = NAN, worst = NAN;
  double settled_median = NAN;
  double z_rms = NAN;  // the motion samples' error per coordinate over their sigma, RMS
  int detected = 0;    // samples whose tips both cameras' settled detector placed (sigma_detected)
  double detected_median = NAN, template_slow_median = NAN;  // theirs, and the template's at the same speeds
  int at_still = 0;    // frames left to their settled sample (motion.still_radius)
};

MotionGrade TrackMotion(const std::string& name, const std::function<void(std::string*)>& edit) {
  std::ifstream in(std::string(AUTOCAL_SOURCE_DIR) + "/samples/default.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  AsPointTip(&yaml);
  yaml.replace(yaml.find("\n  count: 60\n"), 13, "\n  count: 12\n");
  yaml.replace(yaml.find("      motion_blur: true\n"), 24, "      motion_blur: true\n      blur_subframes: 9\n");
  edit(&yaml);
  const fs::path dir = fs::temp_directory_path() / ("autocal_motion_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "config.yaml") << yaml;
  MotionGrade g;
  config::Experiment e;
  config::InputError error;
  EXPECT_TRUE(config::LoadExperiment((dir / "config.yaml").string(), &e, &error)) << error.Format();
  const plan::Plan plan = plan::PlanConfigurations(e.rig, e.plan);
  EXPECT_TRUE(plan.summary.ok) << plan.summary.message;
  const sim::RecordingOptions& ro = e.simulation()->recording;
  sim::RecordingSummary summary;
  std::string err;
  EXPECT_TRUE(sim::WriteRecording(e.simulation()->truth, plan.configurations, ro, dir.string(), &summary, &err)) << err;
  const RecordingFiles files = RecordingFiles::InFolder(dir.string());
  Options o = e.tracker;
  o.motion.enabled = true;
  o.log_offset = ro.clock_offset;  // the clocks as they are: this grades the images, not the timing
  TrackResult result;
  EXPECT_TRUE(Track(files, e.rig, o, &result, &err)) << err;
  g.frames = result.stats.motion.frames;
  g.blurred = result.stats.motion.blurred;
  const sim::Path path(plan.configurations, ro, e.rig.layout.NumJoints());
  const model::Rig& truth = e.simulation()->truth;
  model::RigLayout untimed = truth.layout;
  untimed.timed = false;
  const model::LoopModel loop(untimed);
  const Eigen::VectorXd v = model::WithLayout(truth, untimed).params.Values();
  const double exposure = ro.exposure > 0 ? ro.exposure : 0.5 / ro.fps;
  std::vector<double> errors, settled, detected, template_slow;
  double z2 = 0;
  int wrong_move = 0;
  for (const TrackedSample& s : result.samples) {
    // A moving frame's move is the settled window it ends: the configuration
    // the arm moves to (for a frame in a dwell but outside its settled
    // window, the next one after the dwell's middle); a settled sample has none.
    const double t = s.t - sim::kClockStart;  // on the path's clock
    const int k = path.ConfigurationAt(t);
    const int to = t >= 0.5 * (path.dwell_begin(k) + path.dwell_end(k)) ? k + 1 : k;
    wrong_move += s.sample.move != (s.configuration >= 0 ? -1 : to);
    if (s.configuration >= 0) {
      ++g.settled;
      for (const auto& c : summary.settled)
        if (c.index == s.configuration) {
          settled.push_back(std::hypot(s.sample.u_left - c.uv_left[0], s.sample.v_left - c.uv_left[1]));
          settled.push_back(std::hypot(s.sample.u_right - c.uv_right[0], s.sample.v_right - c.uv_right[1]));
        }
      continue;
    }
    ++g.moving;
    Eigen::Vector2d left = Eigen::Vector2d::Zero(), right = Eigen::Vector2d::Zero();
    for (int k = 0; k < ro.blur_subframes; ++k) {
      const double ts = t + exposure * (k / (ro.blur_subframes - 1.0) - 0.5);
      const model::Prediction p = loop.Predict(v.data(), path.At(ts, nullptr));
      left += p.uv_left / ro.blur_subframes, right += p.uv_right / ro.blur_subframes;
    }
    errors.push_back(std::hypot(s.sample.u_left - left[0], s.sample.v_left - left[1]));
    errors.push_back(std::hypot(s.sample.u_right - right[0], s.sample.v_right - right[1]));
    if (s.sample.sigma == o.motion.sigma_detected) {
      ++g.detected;
      detected.insert(detected.end(), errors.end() - 2, errors.end());
    } else {
      // The template's frames as slow as the detector's: under 50 px/s in the left image.
      const Eigen::Vector2d ahead = loop.Predict(v.data(), path.At(s.t + 1e-3, nullptr)).uv_left;
      const Eigen::Vector2d behind = loop.Predict(v.data(), path.At(s.t - 1e-3, nullptr)).uv_left;
      if ((ahead - behind).norm() / 2e-3 < 50) template_slow.insert(template_slow.end(), errors.end() - 2, errors.end());
    }
    z2 += (errors.end()[-2] * errors.end()[-2] + errors.back() * errors.back()) / (s.sample.sigma * s.sample.sigma);
  }
  g.z_rms = std::sqrt(z2 / std::max<size_t>(1, 2 * errors.size()));
  EXPECT_EQ(wrong_move, 0) << "samples whose move is not the configuration moved to";
  auto quantile = [](std::vector<double> x, double q) {
    std::sort(x.begin(), x.end());
    return x.empty() ? NAN : x[static_cast<size_t>(std::ceil(q * x.size())) - 1];
  };
  g.median = quantile(errors, 0.5), g.p99 = quantile(errors, 0.99), g.worst = quantile(errors, 1.0);
  g.settled_median = quantile(settled, 0.5);
  g.detected_median = quantile(detected, 0.5), g.template_slow_median = quantile(template_slow, 0.5);
  g.at_still = result.stats.motion.at_still;
  std::printf("tracker motion (%s): %d settled samples (median error %.3f px), %d motion samples of %d frames "
              "held (%d blurred): error median %.3f px, 99th percentile %.3f px, max %.3f px; error over sigma "
              "%.2f RMS per coordinate; %d placed by the settled detector (median error %.3f px; the template's "
              "under 50 px/s %.3f px)\n%s",
              name.c_str(), g.settled, g.settled_median, g.moving, g.frames, g.blurred, g.median, g.p99, g.worst, g.z_rms,
              g.detected, g.detected_median, g.template_slow_median, FormatStats(result.stats).c_str());
  fs::remove_all(dir);
  return g;
}

// What the follower reaches today on this recording (measured 2026-12-18,
// with the template fit, frames reached by one pass, and the template's
// pointer beyond its reach: 254 samples from 1284 frames, error median
// 0.039 px, 99th percentile 0.57 px, error over sigma 0.25 RMS with
// sigma_still 0.3, 0.33 with 0.15; with the template averaged over the
// still frames, 2026-12-20: 252 samples, 0.041 px, 0.55 px, 0.25; with the
// slow frames placed by the settled detector: 0.037 px, 0.55 px, 0.34, the
// 72 samples so placed in both cameras 0.013 px (median; 0.020 px where the
// template placed the same frames); with the frames whose tips are still at
// their settled tip left to it (still_radius): 15 of them, 237 samples, 0.041
// px, 0.59 px, 0.35, 57 placed by the detector at 0.013 px; docs/TRACKER.md
// says where the rest go). The bounds keep that from getting worse
// unnoticed, and sigma from claiming more than the samples hold.
TEST(TrackerMotion, FramesOfTheMovingArmBecomeSamples) {
  const MotionGrade g = TrackMotion("default", [](std::string*) {});
  EXPECT_GE(g.settled, 11);
  EXPECT_GE(g.moving, 225);
  EXPECT_GE(g.moving + g.at_still, 240);
  EXPECT_GE(g.at_still, 5);
  EXPECT_LE(g.median, 0.06);
  EXPECT_LE(g.p99, 0.7);
  EXPECT_LE(g.z_rms, 1.0);
  EXPECT_GE(g.detected, 50);
  EXPECT_LE(g.detected_median, 0.017);
}

// An arm that is still creeping when its readings count as settled (here a
// settle_tolerance ten times the default's, and no margin): the moves'
// template must be the tip of the frames where it stood still, centred on
// where those frames saw it. Made of one frame's crop and centred on
// another frame's tip, as it was until 2026-12-20, the moves on this
// recording erred by 0.235 px (median, both cameras); averaged over the still
// frames and centred on their mean tip, by 0.059 px.
TEST(TrackerMotion, ALooselySettledArmsMovesArePlacedByItsStillFrames) {
  const MotionGrade g = TrackMotion("loose", [](std::string* yaml) {
    *yaml += "tracker:\n  settle_tolerance: 2.0e-3\n  settle_margin: 0\n";
  });
  EXPECT_GE(g.settled, 11);
  EXPECT_GE(g.moving, 180);
  EXPECT_LE(g.median, 0.08);
}

}  // namespace
}  // namespace autocal::tracker

#include <opencv2/videoio.hpp>

namespace autocal::tracker {
namespace {

// Bad input: each gives one sentence naming the file and the place.
class TrackerBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("autocal_track_bad_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    for (const char* cam : {"left", "right"}) {
      cv::VideoWriter w((dir_ / (std::string(cam) + ".avi")).string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                        10, cv::Size(64, 48), false);
      for (int f = 0; f < 5; ++f) w << cv::Mat(48, 64, CV_8U, cv::Scalar(80));
      Write(std::string(cam) + "_frames.csv", "frame,t\n0,0\n1,0.1\n2,0.2\n3,0.3\n4,0.4\n");
    }
    Write("joints.csv", "t,joint_1,cam_right,cam_left\n0,0,0,0\n0.2,0,0,0\n0.4,0,0,0\n");
    layout_.arm = {model::Convention::kDH, model::Convention::kDH};
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  RecordingFiles Files() const {
    return RecordingFiles::InFolder(dir_.string());
  }
  std::string Error() {
    TrackResult result;
    std::string error;
    EXPECT_FALSE(Track(Files(), model::Rig(layout_), Options(), &result, &error));
    return error;
  }
  fs::path dir_;
  model::RigLayout layout_;
};

TEST_F(TrackerBadInput, CleanFilesTrackWithoutError) {
  TrackResult result;
  std::string error;
  EXPECT_TRUE(Track(Files(), model::Rig(layout_), Options(), &result, &error)) << error;
  EXPECT_TRUE(result.samples.empty());  // a grey video has no tip
}

TEST_F(TrackerBadInput, MissingColumnNamesTheFileAndLine) {
  Write("joints.csv", "t,joint_1,cam_rite,cam_left\n0,0,0,0\n");
  const std::string e = Error();
  EXPECT_NE(e.find((dir_ / "joints.csv").string() + ":1: missing column 'cam_right'"), std::string::npos) << e;
}

TEST_F(TrackerBadInput, NonIncreasingTimestampsNameTheLine) {
  Write("left_frames.csv", "frame,t\n0,0\n1,0.1\n2,0.1\n3,0.3\n4,0.4\n");
  const std::string e = Error();
  EXPECT_NE(e.find((dir_ / "left_frames.csv").string() + ":4: time 0.1 does not increase"), std::string::npos) << e;
}

TEST_F(TrackerBadInput, NanInTheLogNamesTheLine) {
  Write("joints.csv", "t,joint_1,cam_right,cam_left\n0,0,0,0\n0.2,nan,0,0\n");
  const std::string e = Error();
  EXPECT_NE(e.find((dir_ / "joints.csv").string() + ":3: 'nan' in column joint_1 is not a finite number"),
            std::string::npos) << e;
}

TEST_F(TrackerBadInput, RaggedRowNamesTheLine) {
  Write("joints.csv", "t,joint_1,cam_right,cam_left\n0,0,0,0\n0.2,0,0\n");
  const std::string e = Error();
  EXPECT_NE(e.find((dir_ / "joints.csv").string() + ":3: 3 fields, but the header has 4"), std::string::npos) << e;
}

TEST_F(TrackerBadInput, VideoShorterThanItsTimestampsIsTruncated) {
  Write("right_frames.csv", "frame,t\n0,0\n1,0.1\n2,0.2\n3,0.3\n4,0.4\n5,0.5\n6,0.6\n");
  const std::string e = Error();
  EXPECT_NE(e.find((dir_ / "right.avi").string() + ": the video ends at frame 5"), std::string::npos) << e;
}

TEST_F(TrackerBadInput, MissingVideoCannotBeOpened) {
  fs::remove(dir_ / "left.avi");
  const std::string e = Error();
  EXPECT_NE(e.find((dir_ / "left.avi").string() + ": cannot open the video"), std::string::npos) << e;
}

TEST_F(TrackerBadInput, EmptyLogHasNoRows) {
  Write("joints.csv", "t,joint_1,cam_right,cam_left\n");
  const std::string e = Error();
  EXPECT_NE(e.find((dir_ / "joints.csv").string() + ": no data rows"), std::string::npos) << e;
}

}  // namespace
}  // namespace autocal::tracker

namespace autocal::tracker {
namespace {

TEST_F(TrackerBadInput, DuplicateFrameNumbersNameTheLine) {
  Write("left_frames.csv", "frame,t\n0,0\n1,0.1\n1,0.2\n3,0.3\n4,0.4\n");
  const std::string e = Error();
  EXPECT_NE(e.find((dir_ / "left_frames.csv").string() + ":4: frame 1"), std::string::npos) << e;
}

}  // namespace
}  // namespace autocal::tracker

namespace autocal::tracker {
namespace {

TEST_F(TrackerBadInput, VideosThatDoNotOverlapInTime) {
  Write("right_frames.csv", "frame,t\n0,10\n1,10.1\n2,10.2\n3,10.3\n4,10.4\n");
  const std::string e = Error();
  EXPECT_NE(e.find("the two videos do not overlap in time"), std::string::npos) << e;
  EXPECT_NE(e.find((dir_ / "right_frames.csv").string()), std::string::npos) << e;
}

TEST_F(TrackerBadInput, LogThatDoesNotCoverTheVideos) {
  Write("joints.csv", "t,joint_1,cam_right,cam_left\n100,0,0,0\n100.2,0,0,0\n");
  const std::string e = Error();
  EXPECT_NE(e.find((dir_ / "joints.csv").string() + ": the joint log"), std::string::npos) << e;
  EXPECT_NE(e.find("does not cover the videos"), std::string::npos) << e;
}

TEST_F(TrackerBadInput, FramesBeyondThePartialLogAreCounted) {
  Write("joints.csv", "t,joint_1,cam_right,cam_left\n0,0,0,0\n0.1,0,0,0\n0.25,0,0,0\n");
  TrackResult result;
  std::string error;
  ASSERT_TRUE(Track(Files(), model::Rig(layout_), Options(), &result, &error)) << error;
  EXPECT_EQ(result.stats.frames_outside_log, 4);  // frames at 0.3 and 0.4 s in both videos
}

}  // namespace
}  // namespace autocal::tracker
