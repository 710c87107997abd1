// The tracker on small synthetic recordings whose truth is drawn exactly: a
// textured still background, a "tip" (a bright or coloured disc, or the top of
// a bar) present only while the arm is settled, written as a video or an image
// folder, with or without timestamp files. Each test changes one thing: the
// frame source, the background method, the cue, the pairing, a stop request.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "model/camera.h"
#include "tracker/background.h"
#include "tracker/detect.h"
#include "tracker/jpeg.h"
#include "tracker/refine.h"
#include "tracker/motion.h"
#include "tracker/source.h"
#include "tracker/table.h"
#include "tracker/tracker.h"

namespace autocal::tracker {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 96, kH = 72;
constexpr double kFps = 10;
constexpr int kFrames = 30;                  // 3 s
constexpr double kStillBegin = 1.0, kStillEnd = 2.0;  // the arm is settled
const cv::Point2d kTip(40.3, 30.6);

enum class Shape {
  kBrightDisc,
  kRedDisc,
  kBar,
  kDiscBesideBrightBar,
  kDiscRimCovered,
  kDiscOnAPointer,
  kBigDiscNotchedByAPointer,  // radius 6 px, a dark pointer in front of its right edge
  kBigDiscBeforeAnEdge,       // radius 6 px, in front of a surface that steps from dark to light under it
};

class Synthetic : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("autocal_synth_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    layout_.arm = {model::Convention::kDH, model::Convention::kDH};
    layout_.left.dimensions = layout_.right.dimensions = 2;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The frame at time t: a fixed texture; while the arm moves, a grey block
  // sweeps across; while it is settled, the tip.
  cv::Mat Render(double t, Shape shape) const {
    cv::Mat bg(kH, kW, CV_8UC3);
    cv::RNG rng(7);  // the same texture in every frame (cv::randu would draw a new one)
    rng.fill(bg, cv::RNG::UNIFORM, cv::Scalar::all(60), cv::Scalar::all(140));
    cv::GaussianBlur(bg, bg, cv::Size(5, 5), 1.5);
    if (shape == Shape::kBigDiscNotchedByAPointer)  // an even patch of the room behind the tip
      cv::rectangle(bg, cv::Rect(25, 15, 32, 32), cv::Scalar::all(90), cv::FILLED);
    cv::Mat frame = bg.clone();
    if (t >= kStillBegin && t <= kStillEnd) {
      if (shape == Shape::kDiscBesideBrightBar)  // a lit link just behind the tip, touching it
        cv::rectangle(frame, cv::Rect(static_cast<int>(kTip.x + 2.5), 10, 12, 50), cv::Scalar::all(190), cv::FILLED);
      if (shape == Shape::kDiscOnAPointer)  // a dark pointer, 2 px thick, from behind the tip's centre to the right
        cv::line(frame, cv::Point(40, 31), cv::Point(kW - 1, 31), cv::Scalar::all(25), 2, cv::LINE_8);
      if (shape == Shape::kBigDiscBeforeAnEdge) {  // a link's face behind the tip, darker left of x = 42, lighter right
        cv::rectangle(frame, cv::Rect(20, 12, 22, 40), cv::Scalar::all(165), cv::FILLED);
        cv::rectangle(frame, cv::Rect(42, 12, 20, 40), cv::Scalar::all(25), cv::FILLED);
      }
      const bool big = shape == Shape::kBigDiscNotchedByAPointer || shape == Shape::kBigDiscBeforeAnEdge;
      const double radius = big ? 6.0 : 3.0;
      if (shape != Shape::kBar) {
        // An exact disc of radius 3 px (6 px for the big ones): each pixel's coverage measured on a
        // 16×16 grid (OpenCV's LINE_AA circles are not exact enough here).
        const cv::Scalar colour = shape == Shape::kRedDisc ? cv::Scalar(30, 30, 230) : cv::Scalar::all(255);
        for (int y = 0; y < kH; ++y)
          for (int x = 0; x < kW; ++x) {
            int in = 0;
            for (int j = 0; j < 16; ++j)
              for (int i = 0; i < 16; ++i)
                in += std::hypot(x - 0.5 + (i + 0.5) / 16 - kTip.x, y - 0.5 + (j + 0.5) / 16 - kTip.y) <= radius;
            if (!in) continue;
            cv::Vec3b& p = frame.at<cv::Vec3b>(y, x);
            for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uchar>(p[c] + (colour[c] - p[c]) * in / 256.0);
          }
      }
      if (shape == Shape::kBigDiscNotchedByAPointer)  // 2 px thick, below the centre, from inside the disc to the right,
        cv::rectangle(frame, cv::Rect(42, 32, 40, 2), cv::Scalar::all(88), cv::FILLED);  // as grey as the room
      if (shape == Shape::kDiscRimCovered)  // a dark link in front, over the disc's right side
        cv::rectangle(frame, cv::Rect(static_cast<int>(kTip.x + 1.7), 10, 12, 50), cv::Scalar::all(40), cv::FILLED);
      if (shape == Shape::kBar) cv::rectangle(frame, cv::Rect(38, 30, 5, kH - 30), cv::Scalar::all(20), cv::FILLED);
    } else {
      const int x = static_cast<int>(10 + 25 * t) % kW;
      cv::rectangle(frame, cv::Rect(x, 5, 12, 60), cv::Scalar::all(30), cv::FILLED);
    }
    return frame;
  }

  void Write(const std::string& name, const std::string& text) const { std::ofstream(dir_ / name) << text; }

  // Both cameras, as videos (MJPG would blur the truth; FFV1 is lossless) or
  // image folders; timestamp files unless `container_times`.
  RecordingFiles Make(Shape shape, bool images = false, bool container_times = false, double right_shift = 0) {
    for (const std::string cam : {"left", "right"}) {
      const double shift = cam == "right" ? right_shift : 0;
      std::ostringstream stamps;
      stamps << "t,frame\n";
      cv::VideoWriter writer;
      if (images) fs::create_directories(dir_ / cam);
      else
        writer.open((dir_ / (cam + ".avi")).string(), cv::VideoWriter::fourcc('F', 'F', 'V', '1'), kFps,
                    cv::Size(kW, kH), true);
      for (int f = 0; f < kFrames; ++f) {
        const double t = f / kFps + shift;
        stamps << t << "," << f << "\n";
        const cv::Mat frame = Render(t, shape);
        if (images) {
          char name[32];
          std::snprintf(name, sizeof name, "frame%04d.png", f);
          cv::imwrite((dir_ / cam / name).string(), frame);
        } else {
          writer << frame;
        }
      }
      Write(cam + "_frames.csv", stamps.str());
    }
    std::ostringstream log;
    log << "t,joint_1,cam_right,cam_left\n";
    for (int k = 0; k <= 300; ++k) {
      const double t = k * 0.01;
      const double q = t < kStillBegin ? t : t > kStillEnd ? t - (kStillEnd - kStillBegin) : kStillBegin;
      log << t << "," << q << ",0.1,-0.1\n";
    }
    Write("joints.csv", log.str());
    const std::string ext = images ? "" : ".avi";
    RecordingFiles files = RecordingFiles::InFolder(dir_.string());
    files.left_video = (dir_ / ("left" + ext)).string(), files.right_video = (dir_ / ("right" + ext)).string();
    if (container_times) files.left_timestamps.clear(), files.right_timestamps.clear();
    return files;
  }

  TrackResult TrackOk(const RecordingFiles& files, const Options& o, const TrackHooks& hooks = {}) {
    TrackResult result;
    std::string error;
    EXPECT_TRUE(Track(files, model::Rig(layout_), o, &result, &error, hooks)) << error;
    return result;
  }

  // The left tip's u error with `refine: centroid` and with the default
  // refinement (the disc fit where something touches or covers the tip);
  // the default's sample is checked against kTip to `tolerance`.
  std::pair<double, double> CentroidAndFitErrors(Shape shape, double tolerance) {
    const RecordingFiles files = Make(shape);
    Options centroid;
    centroid.refine = Refine::kCentroid;
    const TrackResult by_centroid = TrackOk(files, centroid);
    const TrackResult fitted = TrackOk(files, Options());
    ExpectTipAt(fitted, kTip, tolerance);
    if (by_centroid.samples.size() != 1 || fitted.samples.size() != 1) {
      ADD_FAILURE() << "one sample each expected";
      return {NAN, NAN};
    }
    return {by_centroid.samples[0].sample.u_left - kTip.x, fitted.samples[0].sample.u_left - kTip.x};
  }

  static void ExpectTipAt(const TrackResult& r, const cv::Point2d& where, double tolerance) {
    std::string why;
    for (const auto& d : r.stats.dropped) why += d.detail + "\n";
    ASSERT_EQ(r.samples.size(), 1u) << why;
    const model::Sample& s = r.samples[0].sample;
    EXPECT_NEAR(s.u_left, where.x, tolerance);
    EXPECT_NEAR(s.v_left, where.y, tolerance);
    EXPECT_NEAR(s.u_right, where.x, tolerance);
    EXPECT_NEAR(s.v_right, where.y, tolerance);
    EXPECT_NEAR(s.readings[0], kStillBegin, 1e-9);  // the interpolated log at the frames' times
  }

  fs::path dir_;
  model::RigLayout layout_;
};

TEST_F(Synthetic, VideoWithTimestampFiles) {
  const TrackResult r = TrackOk(Make(Shape::kBrightDisc), Options());
  ExpectTipAt(r, kTip, 0.05);
  EXPECT_EQ(r.stats.settled, 1);
  EXPECT_GE(r.samples[0].detections, 5);
  EXPECT_GT(r.samples[0].quality_left, 0.5);
  EXPECT_EQ(r.backgrounds.size(), 2u);  // one still segment per camera
  EXPECT_FALSE(r.backgrounds[0].image.empty());
}

TEST_F(Synthetic, ContainerTimestamps) {
  const TrackResult r = TrackOk(Make(Shape::kBrightDisc, false, true), Options());
  ExpectTipAt(r, kTip, 0.05);
}

TEST_F(Synthetic, ImageSequenceFolders) {
  const TrackResult r = TrackOk(Make(Shape::kBrightDisc, true), Options());
  ExpectTipAt(r, kTip, 0.05);
}

TEST_F(Synthetic, ImageSequenceNeedsTimestampsOfEveryImage) {
  RecordingFiles files = Make(Shape::kBrightDisc, true);
  Write("left_frames.csv", "t,frame\n0,0\n0.1,1\n");
  TrackResult r;
  std::string error;
  EXPECT_FALSE(Track(files, model::Rig(layout_), Options(), &r, &error));
  EXPECT_NE(error.find("2 timestamp rows, but " + (dir_ / "left").string() + " holds 30 images"), std::string::npos)
      << error;
  files.left_timestamps.clear();
  EXPECT_FALSE(Track(files, model::Rig(layout_), Options(), &r, &error));
  EXPECT_NE(error.find("an image sequence needs a timestamp CSV"), std::string::npos) << error;
}

TEST_F(Synthetic, EveryBackgroundMethodFindsTheTip) {
  const RecordingFiles files = Make(Shape::kBrightDisc);
  for (BackgroundMethod m : {BackgroundMethod::kMedian, BackgroundMethod::kMog2, BackgroundMethod::kKnn,
                             BackgroundMethod::kCnt}) {
    SCOPED_TRACE(BackgroundMethodNames()(m));
    Options o;
    o.background = m;
    // CNT's background is the least exact near the tip (measured 0.15 px off).
    ExpectTipAt(TrackOk(files, o), kTip, m == BackgroundMethod::kCnt ? 0.25 : 0.1);
  }
}

// A bright surface touching the tip pulls the intensity centroid towards it;
// the disc fitted to the rest of the tip not.
TEST_F(Synthetic, CircleRefinementResistsABrightNeighbour) {
  // Measured: the disc fit −0.007 px (the circle through the outline alone: 0.16 px).
  const auto [bias, left] = CentroidAndFitErrors(Shape::kDiscBesideBrightBar, 0.05);
  std::printf("tip beside a bright bar: centroid off by %.3f px, disc fit by %.3f px\n", bias, left);
  EXPECT_GT(bias, 0.5);  // the case the circle is for
}

// The pointer that carries the tip, behind it: its dark stem touches the rim
// on one side, and the rim's pixels there blend with it instead of the
// background, so the intensity centroid moves away from it. The tip's disc
// is fitted to the pixels' shares of it elsewhere.
TEST_F(Synthetic, APointerBehindTheTipDoesNotPushItsCentre) {
  const auto [bias, left] = CentroidAndFitErrors(Shape::kDiscOnAPointer, 0.02);
  std::printf("tip on a dark pointer: centroid off by %.3f px, disc fit by %.3f px\n", bias, left);
  EXPECT_LT(bias, -0.015);  // away from the pointer (measured −0.024 px): what the disc fit removes
  EXPECT_LT(std::abs(left), std::abs(bias) / 3);  // measured −0.005 px
}

// The pointer in front of the disc's edge, seen from its side: a notch that
// the outline's gap lets pass, and as grey as the room behind it, so nothing
// touches the rim beyond it. The centroid moves away from the notch, and so,
// less, does the outline's circle: before the tracker looked inside the disc
// (2026-12-22) the circle was taken, 0.094 px off. Now the notch and its
// blended edge are left out of the disc's fit.
TEST_F(Synthetic, APointerInFrontOfTheDiscsEdgeDoesNotPushItsCentre) {
  const auto [bias, left] = CentroidAndFitErrors(Shape::kBigDiscNotchedByAPointer, 0.03);
  std::printf("tip notched by a pointer in front: centroid off by %.3f px, disc fit by %.3f px\n", bias, left);
  EXPECT_LT(bias, -0.1);
  EXPECT_LT(std::abs(left), std::abs(bias) / 5);  // measured −0.002 px
}

// In front of a surface all round (a link's face behind the tip), with the
// face's shading stepping under the tip: the rim blends with the face, not
// with the learned background. The disc is fitted with each rim pixel's
// background taken from just beyond the rim; before (2026-12-22) the
// outline's circle was taken, 0.217 px off.
TEST_F(Synthetic, ATipInFrontOfASteppedSurfaceKeepsItsCentre) {
  const auto [bias, left] = CentroidAndFitErrors(Shape::kBigDiscBeforeAnEdge, 0.03);
  std::printf("tip before a stepped surface: centroid off by %.3f px, disc fit by %.3f px\n", bias, left);
  EXPECT_LT(std::abs(left), std::abs(bias) / 5);  // measured −0.000 px
}

// Part of the rim covered: the tip is rejected, not estimated from the rest.
TEST_F(Synthetic, ATipWithItsRimCoveredGivesNoSample) {
  Options o;
  o.max_elongation = 2;  // let the cut disc pass the shape test: the outline's gap must reject it
  const TrackResult r = TrackOk(Make(Shape::kDiscRimCovered), o);
  EXPECT_TRUE(r.samples.empty());
  EXPECT_GT(r.stats.left.verdicts[static_cast<int>(Verdict::kCovered)], 0);
  ASSERT_EQ(r.stats.dropped.size(), 1u);
  EXPECT_NE(r.stats.dropped[0].detail.find("rim partly covered"), std::string::npos) << r.stats.dropped[0].detail;
}

TEST_F(Synthetic, ColourCue) {
  Options o;
  o.cue = Cue::kColour;
  o.hue_min = 170, o.hue_max = 10;  // red wraps through 0
  ExpectTipAt(TrackOk(Make(Shape::kRedDisc), o), kTip, 0.1);
  // The bright cue does not take a red disc for the tip.
  EXPECT_TRUE(TrackOk(Make(Shape::kRedDisc), Options()).samples.empty());
}

TEST_F(Synthetic, SilhouetteCueTakesTheTopOfTheBar) {
  Options o;
  o.cue = Cue::kSilhouette;
  o.silhouette_dx = 0, o.silhouette_dy = -1;
  o.silhouette_radius = 1.5;
  // The bar spans x 38–42 and starts at y 30: its top is near (40, 30.5).
  ExpectTipAt(TrackOk(Make(Shape::kBar), o), cv::Point2d(40, 30.5), 0.6);
}

TEST_F(Synthetic, FramesFurtherApartThanThePairToleranceAreNotPaired) {
  const RecordingFiles files = Make(Shape::kBrightDisc, false, false, 0.04);
  Options o;
  o.pair_tolerance = 0.02;
  TrackResult r = TrackOk(files, o);
  EXPECT_GT(r.stats.unpaired, 0);
  EXPECT_EQ(r.stats.pairs, 0);
  EXPECT_TRUE(r.samples.empty());
  ASSERT_EQ(r.stats.dropped.size(), 1u);
  o.pair_tolerance = 0.05;
  r = TrackOk(files, o);
  EXPECT_EQ(r.stats.unpaired, 0);
  EXPECT_EQ(r.samples.size(), 1u);
}

TEST_F(Synthetic, AGapInTheLogIsNotInterpolatedAcross) {
  const RecordingFiles files = Make(Shape::kBrightDisc);
  std::ifstream in(files.joint_log);
  std::ostringstream kept;
  std::string line;
  std::getline(in, line);
  kept << line << "\n";
  while (std::getline(in, line)) {
    const double t = std::stod(line);
    if (t < 1.40 || t > 1.52) kept << line << "\n";  // 0.13 s without a row, inside the settled time
  }
  Write("joints.csv", kept.str());
  const TrackResult r = TrackOk(files, Options());
  // The gap splits the settled run; its frames are not paired with made-up angles.
  for (const TrackedSample& s : r.samples) EXPECT_TRUE(s.t < 1.40 || s.t > 1.52) << s.t;
}

TEST_F(Synthetic, OverlayVideosShowEveryExaminedFrame) {
  TrackHooks hooks;
  hooks.overlay_dir = (dir_ / "overlay").string();
  const TrackResult r = TrackOk(Make(Shape::kBrightDisc), Options(), hooks);
  for (const std::string cam : {"left", "right"}) {
    cv::VideoCapture cap((dir_ / "overlay" / (cam + "_overlay.avi")).string());
    ASSERT_TRUE(cap.isOpened()) << cam;
    int frames = 0;
    cv::Mat f;
    while (cap.read(f)) ++frames;
    EXPECT_EQ(frames, cam == "left" ? r.stats.left.examined : r.stats.right.examined);
  }
}

// A stop asked for at the first progress report ends the tracking before any
// frame is read, however quickly the recording would track. (With a first report
// only after 100 ms, a recording that tracked faster could not be stopped.)
TEST_F(Synthetic, AStopRequestEndsCleanly) {
  TrackHooks hooks;
  int reports = 0;
  hooks.progress = [&](const TrackProgress& p) {
    EXPECT_EQ(reports > 0 || p.frames_done == 0, true);
    ++reports;
    return false;
  };
  const TrackResult r = TrackOk(Make(Shape::kBrightDisc), Options(), hooks);
  EXPECT_TRUE(r.stats.stopped);
  EXPECT_EQ(r.stats.left.frames + r.stats.right.frames, 0);
  EXPECT_TRUE(r.samples.empty());
  EXPECT_TRUE(r.stats.dropped.empty());  // a stop is not a configuration without a tip
}

TEST_F(Synthetic, UnreadableVideo) {
  RecordingFiles files = Make(Shape::kBrightDisc);
  std::ofstream(files.left_video, std::ios::trunc) << "this is not a video";
  TrackResult r;
  std::string error;
  EXPECT_FALSE(Track(files, model::Rig(layout_), Options(), &r, &error));
  EXPECT_NE(error.find(files.left_video + ": cannot open the video"), std::string::npos) << error;
}

TEST_F(Synthetic, VideoLongerThanItsTimestamps) {
  RecordingFiles files = Make(Shape::kBrightDisc);
  std::ostringstream stamps;
  stamps << "t,frame\n";
  for (int f = 0; f < kFrames - 2; ++f) stamps << f / kFps << "," << f << "\n";
  Write("right_frames.csv", stamps.str());
  TrackResult r;
  std::string error;
  EXPECT_FALSE(Track(files, model::Rig(layout_), Options(), &r, &error));
  EXPECT_NE(error.find(files.right_video + ": the video has more frames than the 28"), std::string::npos) << error;
}

TEST_F(Synthetic, InfiniteReadingNamesTheLine) {
  RecordingFiles files = Make(Shape::kBrightDisc);
  Write("joints.csv", "t,joint_1,cam_right,cam_left\n0,0,0,0\n0.01,inf,0,0\n");
  TrackResult r;
  std::string error;
  EXPECT_FALSE(Track(files, model::Rig(layout_), Options(), &r, &error));
  EXPECT_NE(error.find(files.joint_log + ":3: 'inf' in column joint_1 is not a finite number"), std::string::npos)
      << error;
}

TEST_F(Synthetic, MisnamedColumnListsTheHeader) {
  RecordingFiles files = Make(Shape::kBrightDisc);
  Write("left_frames.csv", "time,frame\n0,0\n");
  TrackResult r;
  std::string error;
  EXPECT_FALSE(Track(files, model::Rig(layout_), Options(), &r, &error));
  EXPECT_NE(error.find(files.left_timestamps + ":1: missing column 't' (the header has time, frame)"),
            std::string::npos) << error;
}

TEST(FrameSource, KindsFromTheSourceString) {
  EXPECT_EQ(KindOf("camera:0"), SourceKind::kLive);
  EXPECT_EQ(KindOf("rtsp://192.168.1.10/stream"), SourceKind::kLive);
  EXPECT_EQ(KindOf(fs::temp_directory_path().string()), SourceKind::kImageSequence);
  EXPECT_EQ(KindOf("left.avi"), SourceKind::kVideoFile);
  std::string error;
  EXPECT_EQ(OpenSource("camera:x", "", &error), nullptr);
  EXPECT_NE(error.find("camera:N"), std::string::npos) << error;
}

// The frame in which a lens images a ball round (BallStretch), against the
// closed forms θ off the axis: an equidistant lens without distortion
// squashes the ball's image along the radius by θ / sin θ, a pinhole
// stretches it along the radius by 1 / cos θ (so the frame stretches the
// tangential axis).
TEST(BallStretch, IsTheLensesClosedFormOffTheAxis) {
  const double u = 400 + 180, v = 300 - 120, rho = std::hypot(u - 400, v - 300);
  const Eigen::Vector2d radial = Eigen::Vector2d(u - 400, v - 300) / rho;
  for (const model::CameraModel m : {model::CameraModel::kEquidistant, model::CameraModel::kPinholeOpenCv}) {
    Eigen::VectorXd k = Eigen::VectorXd::Zero(model::NumCameraParameters(m));
    k[model::kF] = 300, k[model::kAspect] = 1, k[model::kUOff] = -400, k[model::kVOff] = -300;
    Eigen::Matrix2d stretch;
    ASSERT_TRUE(BallStretch(m, k.data(), u, v, &stretch));
    const bool fisheye = m == model::CameraModel::kEquidistant;
    const double theta = fisheye ? rho / 300 : std::atan(rho / 300);
    const double expected = fisheye ? theta / std::sin(theta) : 1 / std::cos(theta);
    const Eigen::Vector2d stretched = fisheye ? radial : Eigen::Vector2d(-radial.y(), radial.x());
    EXPECT_NEAR(stretched.dot(stretch * stretched), expected, 1e-9) << model::CameraModelNames()(m);
    EXPECT_NEAR((stretch * stretched - expected * stretched).norm(), 0, 1e-9);
  }
}

// A ball seen through a 185° fisheye 145 px off its axis, where the lens
// squashes its image by 6 % along the radius, in front of a surface that
// moves with the arm under its lower half (a link: the frame holds it, the
// background does not), drawn exactly: each pixel's coverage by the rays
// within the ball's angular radius on an 8×8 grid through the lens's
// inverse. The frame is a 64×64 crop at `origin` in the camera's image, as
// the slow frames' detector sees one. Fitted in the lens's frame the tip is
// the drawn image's centroid to 0.02 px (0.006); fitted as a circle in
// the image's frame it is 0.65 px off, along the squashed ellipse's long
// axis, where the circle through the untouched upper half of its outline
// lands.
TEST(Detect, ASquashedTouchedTipIsFittedInTheLensFrame) {
  constexpr int kSize = 64, kGrid = 8;
  const cv::Point origin(224, 353);
  Lens lens{model::CameraModel::kEquidistant, Eigen::VectorXd::Zero(model::kNumEquidistantParams)};
  lens.k[model::kF] = 237, lens.k[model::kAspect] = 1, lens.k[model::kUOff] = -400, lens.k[model::kVOff] = -400;
  lens.k[model::kFisheyeK1] = 0.02, lens.k[model::kFisheyeK2] = -0.005;
  Eigen::Vector3d centre;
  ASSERT_TRUE(model::Unproject(lens.model, lens.k.data(), 256.3, 384.7, &centre));
  const double cos_radius = std::cos(0.05);  // the ball's angular radius: about 12 px across
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> texture(-12, 12);
  cv::Mat background(kSize, kSize, CV_8U), grey(kSize, kSize, CV_8U);
  double sum = 0, su = 0, sv = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      int in = 0;
      for (int j = 0; j < kGrid; ++j)
        for (int i = 0; i < kGrid; ++i) {
          const double u = origin.x + x - 0.5 + (i + 0.5) / kGrid, v = origin.y + y - 0.5 + (j + 0.5) / kGrid;
          Eigen::Vector3d ray;
          ASSERT_TRUE(model::Unproject(lens.model, lens.k.data(), u, v, &ray));
          if (ray.dot(centre) > cos_radius) ++in, su += u - origin.x, sv += v - origin.y;
        }
      sum += in;
      const double share = static_cast<double>(in) / (kGrid * kGrid), behind_scene = 70 + texture(rng);
      const double behind = y > 33 ? 150 : behind_scene;  // the link under the tip's lower half
      background.at<uchar>(y, x) = cv::saturate_cast<uchar>(behind_scene);
      grey.at<uchar>(y, x) = cv::saturate_cast<uchar>(share * 250 + (1 - share) * behind);
    }
  const Eigen::Vector2d truth(su / sum, sv / sum);
  Options o;
  o.max_area = 1000;
  auto error = [&](const Lens* with) {
    const Detection d = MakeTipDetector(o, with)->Detect(grey, grey, background, nullptr, origin);
    EXPECT_EQ(d.verdict, Verdict::kFound);
    return d.tips.empty() ? 1e9 : std::hypot(d.tips.front().u - truth.x(), d.tips.front().v - truth.y());
  };
  const double in_lens = error(&lens), in_image = error(nullptr);
  std::printf("squashed touched tip: %.4f px off in the lens's frame, %.4f px in the image's\n", in_lens, in_image);
  EXPECT_LE(in_lens, 0.02);
  EXPECT_GE(in_image, 0.2);
}

// A tip 6 px in radius, drawn exactly (8×8 sub-pixels), on a textured
// surface and beside a lit link that touches it on its right (`link`), the
// whole frame then blurred by a Gaussian point-spread of σ `blur` (the
// learned background too, without the tip and the link). `truth` is the
// drawn disc's centroid.
struct SoftTip {
  cv::Mat grey, background;
  Eigen::Vector2d truth;
};
// `shaft`: a dark pointer (grey 30, 3 px wide) in front of the tip, from
// inside the disc out across its rim to the left, as a pointer coming
// toward the camera from the tip is seen.
SoftTip DrawSoftTip(double blur, bool link, bool shaft = false) {
  constexpr int kSize = 64, kGrid = 8;
  const Eigen::Vector2d centre(31.3, 30.6);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> texture(-15, 15);
  cv::Mat scene(kSize, kSize, CV_32F), room(kSize, kSize, CV_32F);
  double sum = 0, su = 0, sv = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      int in = 0;
      for (int j = 0; j < kGrid; ++j)
        for (int i = 0; i < kGrid; ++i) {
          const double u = x - 0.5 + (i + 0.5) / kGrid, v = y - 0.5 + (j + 0.5) / kGrid;
          if (std::hypot(u - centre.x(), v - centre.y()) < 6.0) ++in, su += u, sv += v;
        }
      sum += in;
      const double share = static_cast<double>(in) / (kGrid * kGrid), behind_room = 70 + texture(rng);
      const double behind = link && x >= 37 && y >= 20 && y < 44 ? 150 : behind_room;
      room.at<float>(y, x) = static_cast<float>(behind_room);
      scene.at<float>(y, x) = static_cast<float>(share * 240 + (1 - share) * behind);
      if (shaft && x <= 28 && y >= 29 && y < 32) scene.at<float>(y, x) = 30;
    }
  if (blur > 0) {
    cv::GaussianBlur(scene, scene, cv::Size(0, 0), blur);
    cv::GaussianBlur(room, room, cv::Size(0, 0), blur);
  }
  SoftTip t;
  scene.convertTo(t.grey, CV_8U);
  room.convertTo(t.background, CV_8U);
  t.truth = Eigen::Vector2d(su / sum, sv / sum);
  return t;
}

// A tip's blur as EdgeBlur measures it, against the σ it was drawn with.
TEST(EdgeBlur, MeasuresThePointSpreadOfTheLens) {
  for (const double blur : {0.0, 0.6, 1.0, 1.5}) {
    const SoftTip t = DrawSoftTip(blur, false);
    Outline outline;
    OutlineFrame frame;
    const cv::Rect box(20, 19, 24, 24);
    ASSERT_TRUE(CircleCentre(t.grey, t.background, box, 200, 8, &outline, &frame));
    double seen = -1;
    ASSERT_TRUE(EdgeBlur(t.grey, t.background, box, 240, outline, frame, &seen)) << blur;
    std::printf("drawn with σ %.1f px: measured %.3f px\n", blur, seen);
    EXPECT_NEAR(seen, blur, blur > 0 ? 0.08 : 0.2);
  }
}

// Through a soft lens (σ 1 px) a lit link touching the tip blurs into its
// rim and into the ring just beyond it. A detector that has learned the
// lens's blur from its earlier tips (EdgeBlur, from the 9th on) starts the
// touch ring beyond the tip's halo and fits the disc through the blur; a
// fresh one fits it as a sharp lens would, and the link's blurred light
// pulls the tip toward it.
TEST(Detect, ATouchedTipThroughASoftLensIsFittedThroughItsBlur) {
  const SoftTip t = DrawSoftTip(1.0, true);
  Options o;
  o.max_area = 1000;
  auto error = [&](TipDetector& detector) {
    const Detection d = detector.Detect(t.grey, t.grey, t.background);
    EXPECT_EQ(d.verdict, Verdict::kFound);
    return d.tips.empty() ? 1e9 : std::hypot(d.tips.front().u - t.truth.x(), d.tips.front().v - t.truth.y());
  };
  const std::unique_ptr<TipDetector> detector = MakeTipDetector(o);
  const double fresh = error(*detector);
  for (int k = 0; k < 9; ++k) error(*detector);
  const double learned = error(*detector);
  std::printf("touched tip through a soft lens: %.4f px off with its blur learned, %.4f px without\n", learned, fresh);
  EXPECT_LE(learned, 0.05);
  EXPECT_GE(fresh, 2 * learned);
}

// Through a soft lens (σ 1.2 px) a dark pointer in front of the tip's edge
// darkens the disc beyond the pixels it covers: its blur reaches a pixel
// or two further, by less than the dark pixels' margin. Left in, those
// pixels push the centre away from the pointer (by 0.064 px here); with the
// pixels within 2 σ of a dark one left out, 0.005 px.
TEST(Detect, APointerInFrontOfATipThroughASoftLensDoesNotPushIt) {
  const SoftTip t = DrawSoftTip(1.2, false, true);
  Options o;
  o.max_area = 1000;
  const std::unique_ptr<TipDetector> detector = MakeTipDetector(o);
  Detection d;
  for (int k = 0; k < 10; ++k) d = detector->Detect(t.grey, t.grey, t.background);  // its blur learned
  ASSERT_EQ(d.verdict, Verdict::kFound);
  ASSERT_FALSE(d.tips.empty());
  const double along = d.tips.front().u - t.truth.x();  // + away from the pointer, which leaves to the left
  std::printf("a pointer in front of a soft tip: %+.4f px along it, %+.4f across\n", along,
              d.tips.front().v - t.truth.y());
  EXPECT_LT(std::abs(along), 0.02);
}

// A lens that loses 35 % of the light at its corners (vignetting), a tip of
// peak 240 at the centre: in a corner it peaks at 160, under the bright
// threshold (200). A detector that has seen the tip at 40 places across the
// image fits the fall-off from their peaks and lowers the threshold where
// the lens dims: it finds the corner's tip, which a fresh one does not.
TEST(Detect, TheBrightThresholdFollowsTheLenssFallOff) {
  constexpr int kW2 = 320, kH2 = 240;
  const double cx = (kW2 - 1) / 2.0, cy = (kH2 - 1) / 2.0;
  auto frame = [&](const Eigen::Vector2d& at, cv::Mat* grey, cv::Mat* background) {
    cv::Mat room(kH2, kW2, CV_32F), scene(kH2, kW2, CV_32F);
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> texture(60, 100);
    for (int y = 0; y < kH2; ++y)
      for (int x = 0; x < kW2; ++x) {
        int in = 0;
        for (int j = 0; j < 4; ++j)
          for (int i = 0; i < 4; ++i)
            in += std::hypot(x - 0.5 + (i + 0.5) / 4 - at.x(), y - 0.5 + (j + 0.5) / 4 - at.y()) < 4.0;
        const double fall = 1 - 0.35 * ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (cx * cx + cy * cy);
        const double behind = texture(rng), share = in / 16.0;
        room.at<float>(y, x) = static_cast<float>(behind * fall);
        scene.at<float>(y, x) = static_cast<float>((share * 240 + (1 - share) * behind) * fall);
      }
    scene.convertTo(*grey, CV_8U);
    room.convertTo(*background, CV_8U);
  };
  Options o;
  const std::unique_ptr<TipDetector> learned = MakeTipDetector(o), fresh = MakeTipDetector(o);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(20, kW2 - 20), v(20, kH2 - 20);
  int found = 0;
  for (int k = 0; k < 40; ++k) {
    cv::Mat grey, background;
    frame(Eigen::Vector2d(u(rng), v(rng)), &grey, &background);
    found += learned->Detect(grey, grey, background).verdict == Verdict::kFound;
  }
  std::printf("tips found in 40 frames across a vignetted lens: %d\n", found);
  EXPECT_GE(found, 30);
  const Eigen::Vector2d corner(14.3, 12.6);
  cv::Mat grey, background;
  frame(corner, &grey, &background);
  const Detection with = learned->Detect(grey, grey, background), without = fresh->Detect(grey, grey, background);
  EXPECT_NE(without.verdict, Verdict::kFound);
  ASSERT_EQ(with.verdict, Verdict::kFound);
  // Within a quarter pixel: 0.15 px, on a rough unblurred texture behind a
  // small tip drawn with 4×4 sub-pixels.
  EXPECT_LE(std::hypot(with.tip.u - corner.x(), with.tip.v - corner.y()), 0.25);
}

// A light switched on (or an exposure loop's step): the frame is lit 30 %
// brighter than its learned background, and a fifth of it is an arm that
// was not there. LightRatio finds the 1.3 from the rest, and the background
// as lit is the learned one scaled by it; lit as learned, it is the learned
// one itself.
TEST(LitBackground, AFrameLitBrighterIsComparedWithItsBackgroundLitSo) {
  const SoftTip t = DrawSoftTip(0.0, false);
  cv::Mat brighter;
  t.grey.convertTo(brighter, CV_8U, 1.3);
  cv::rectangle(brighter, cv::Rect(0, 0, 64, 13), cv::Scalar(30), cv::FILLED);  // the arm, dark
  EXPECT_NEAR(LightRatio(brighter, t.background), 1.3, 0.02);
  cv::Mat scratch;
  EXPECT_EQ(LitBackground(t.grey, t.background, &scratch).data, t.background.data);
  const cv::Mat& lit = LitBackground(brighter, t.background, &scratch);
  EXPECT_EQ(lit.data, scratch.data);
  EXPECT_NEAR(cv::mean(lit)[0] / cv::mean(t.background)[0], 1.3, 0.02);
}

// The tip followed through a move (tracker/motion.h): a bright disc drawn
// as a true streak (64 sub-positions over the exposure) on a textured still
// background, accelerating from one still position to another, with a thin
// pointer attached. Every frame found by both passes is at the streak's mean
// position, by the centroid alone and, with the still tips' crops given, by
// the template fit; a frame whose streak is longer than max_speed_px is
// counted as blurred, and a disc that vanishes ends each pass there (the
// frames on either side are found by one pass each).
TEST(FollowMove, FindsTheStreaksMeanPositionFromBothEnds) {
  constexpr int kW2 = 160, kH2 = 120, kSteps = 20;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> level(60, 150);
  cv::Mat texture(kH2, kW2, CV_32F);
  for (int y = 0; y < kH2; ++y)
    for (int x = 0; x < kW2; ++x) texture.at<float>(y, x) = static_cast<float>(level(rng));
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 2.0);
  const cv::Point2d from(30.3, 40.6), to(120.7, 80.2);
  // Minimum-jerk progress along the line, frame k at t = k / kSteps.
  auto at = [&](double t) {
    const double s = t <= 0 ? 0 : t >= 1 ? 1 : t * t * t * (10 - 15 * t + 6 * t * t);
    return from + s * (to - from);
  };
  const double exposure = 0.5 / kSteps;
  auto draw = [&](double t, bool visible, cv::Point2d* mean) {
    cv::Mat acc = cv::Mat::zeros(kH2, kW2, CV_32F);
    *mean = cv::Point2d(0, 0);
    constexpr int kSub = 64;
    for (int k = 0; k < kSub; ++k) {
      const cv::Point2d p = at(t + exposure * ((k + 0.5) / kSub - 0.5));
      *mean += p / kSub;
      cv::Mat frame = texture.clone();
      // The pointer: a thin grey bar up and to the left of the tip.
      auto fixed = [](const cv::Point2d& q) {  // 4 fractional bits
        return cv::Point(static_cast<int>(std::lround(q.x * 16)), static_cast<int>(std::lround(q.y * 16)));
      };
      cv::line(frame, fixed(p - cv::Point2d(3, 3)), fixed(p - cv::Point2d(25, 25)), cv::Scalar(170), 1, cv::LINE_AA, 4);
      // The disc by its exact coverage (8 × 8 supersampled around it):
      // OpenCV's anti-aliased circle changes shape with the sub-pixel phase,
      // by enough to move a template fit 0.1 px.
      if (visible) {
        const cv::Rect box(static_cast<int>(p.x) - 6, static_cast<int>(p.y) - 6, 14, 14);
        cv::Mat big = cv::Mat::zeros(box.height * 8, box.width * 8, CV_32F), cover;
        cv::circle(big, fixed((p - cv::Point2d(box.tl()) + cv::Point2d(0.5, 0.5)) * 8 - cv::Point2d(0.5, 0.5)),
                   4 * 8 * 16, cv::Scalar(1), cv::FILLED, cv::LINE_8, 4);
        cv::resize(big, cover, box.size(), 0, 0, cv::INTER_AREA);
        cv::Mat f = frame(box);
        f = f.mul(1 - cover) + 250 * cover;
      }
      acc += frame;
    }
    cv::Mat out;
    acc.convertTo(out, CV_8U, 1.0 / kSub);
    return out;
  };
  cv::Mat background;
  texture.convertTo(background, CV_8U);
  Options o;
  o.motion.enabled = true;
  // The still tips, with and without a crop of their settled frame (without:
  // the streak's centroid, unfitted).
  auto still = [&](const cv::Point2d& p, double t, bool with_crop) {
    StillTip tip{p, t, 250, {}, {}};
    if (with_crop) {
      cv::Point2d unused;
      const cv::Rect box(cv::Point(static_cast<int>(std::lround(p.x)) - 16, static_cast<int>(std::lround(p.y)) - 16),
                         cv::Size(32, 32));
      tip.patch = draw(t, true, &unused)(box).clone(), tip.origin = box.tl();
    }
    return tip;
  };
  double worst_of[2] = {0, 0};
  for (const bool with_crop : {false, true})
    for (const bool hide_middle : {false, true}) {
      SCOPED_TRACE(std::string(hide_middle ? "the disc hidden in frame 10" : "visible throughout") +
                   (with_crop ? ", fitted" : ", centroid"));
      std::vector<cv::Mat> images;
      std::vector<DecodedRows> decoded;
      std::vector<FrameRows*> frames;
      std::vector<double> times;
      std::vector<cv::Point2d> truth(kSteps - 1);
      for (int k = 1; k < kSteps; ++k) {
        times.push_back(static_cast<double>(k) / kSteps);
        images.push_back(draw(times.back(), !(hide_middle && k == 10), &truth[k - 1]));
      }
      decoded.reserve(images.size());
      for (const cv::Mat& m : images) decoded.emplace_back(m);
      for (DecodedRows& d : decoded) frames.push_back(&d);
      const std::vector<MotionFix> fixes =
          FollowMove(frames, times, background, still(from, 0.0, with_crop), still(to, 1.0, with_crop), o);
      ASSERT_EQ(fixes.size(), frames.size());
      int found = 0, blurred = 0;
      double worst = 0;
      for (size_t i = 0; i < fixes.size(); ++i) {
        if (hide_middle && i + 1 == 10) {
          EXPECT_EQ(fixes[i].status, MotionFix::Status::kLost) << "frame " << i + 1;
        }
        if (fixes[i].status == MotionFix::Status::kBlurred) ++blurred;
        if (fixes[i].status != MotionFix::Status::kFound) continue;
        ++found;
        worst = std::max(worst, std::hypot(fixes[i].u - truth[i].x, fixes[i].v - truth[i].y));
        EXPECT_LE(fixes[i].streak, o.motion.max_speed_px);
      }
      // The fastest frames travel 4.6 px in their exposure (half a frame),
      // under max_speed_px, so every frame is found. With the disc hidden in
      // one, the frames before it are reached by the forward pass alone and
      // those after by the backward one: taken where the template fit checks
      // them, not without the crops.
      EXPECT_EQ(found, !hide_middle ? kSteps - 1 : with_crop ? kSteps - 2 : 0);
      EXPECT_EQ(blurred, 0);
      worst_of[with_crop] = std::max(worst_of[with_crop], worst);
      if (!with_crop || hide_middle) continue;
      // A frame before the move starts and one after it ends show the still
      // tips again: at_still, where none of the moving frames 0.3 px or more
      // from both still tips is; with still_radius 0, none is.
      cv::Point2d unused;
      images.insert(images.begin(), draw(-1.0 / kSteps, true, &unused));
      images.push_back(draw(1 + 1.0 / kSteps, true, &unused));
      times.insert(times.begin(), -1.0 / kSteps), times.push_back(1 + 1.0 / kSteps);
      truth.insert(truth.begin(), from), truth.push_back(to);
      decoded.clear(), frames.clear();
      for (const cv::Mat& m : images) decoded.emplace_back(m);
      for (DecodedRows& d : decoded) frames.push_back(&d);
      for (const double radius : {o.motion.still_radius, 0.0}) {
        Options r = o;
        r.motion.still_radius = radius;
        const std::vector<MotionFix> padded =
            FollowMove(frames, times, background, still(from, 0.0, true), still(to, 1.0, true), r);
        ASSERT_EQ(padded.size(), frames.size());
        for (size_t i = 0; i < padded.size(); ++i) {
          ASSERT_EQ(padded[i].status, MotionFix::Status::kFound) << "frame " << i;
          const bool still_frame = i == 0 || i + 1 == padded.size();
          const bool moved = std::min(cv::norm(truth[i] - from), cv::norm(truth[i] - to)) >= 0.3;
          if (radius > 0 && still_frame) {
            EXPECT_TRUE(padded[i].at_still) << "frame " << i;
          }
          if (radius == 0 || moved) {
            EXPECT_FALSE(padded[i].at_still) << "frame " << i << ", radius " << radius;
          }
        }
      }
    }
  std::printf("follower on a synthetic move: worst error %.3f px by the centroid, %.3f px fitted\n", worst_of[0],
              worst_of[1]);
  // Measured: 0.079 px by the centroid (the pointer's first pixels pull
  // it), 0.037 px fitted.
  EXPECT_LT(worst_of[0], 0.1);
  EXPECT_LT(worst_of[1], 0.05);
}

// A video file's frames as the tracker's source gives them (FFmpeg's
// libraries, libjpeg-turbo for grey MJPEG) against OpenCV's capture of the
// same file: the same number of frames at the container's times, the same
// pixels up to the decoders' rounding, grey or colour; and a frame read after
// others were skipped (Grab without Retrieve) is the frame read in sequence.
TEST(FrameSource, AVideoFileReadsAsOpenCvsCaptureDoes) {
  const fs::path dir = fs::temp_directory_path() / ("autocal_source_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> level(40, 200);
  cv::Mat texture(120, 160, CV_8UC3);
  for (int y = 0; y < texture.rows; ++y)
    for (int x = 0; x < texture.cols; ++x) texture.at<cv::Vec3b>(y, x) = cv::Vec3b(level(rng), level(rng), level(rng));
  cv::GaussianBlur(texture, texture, cv::Size(5, 5), 1.5);
  constexpr int kCount = 24;
  for (const char* codec : {"MJPG", "FFV1"}) {
    SCOPED_TRACE(codec);
    const std::string path = (dir / (std::string(codec) + ".avi")).string();
    {
      cv::VideoWriter writer(path, cv::VideoWriter::fourcc(codec[0], codec[1], codec[2], codec[3]), 25,
                             texture.size(), true);
      ASSERT_TRUE(writer.isOpened());
      for (int f = 0; f < kCount; ++f) {
        cv::Mat frame = texture.clone();
        cv::circle(frame, cv::Point(20 + 5 * f, 60), 6, cv::Scalar(40, 90, 250), cv::FILLED);
        writer << frame;
      }
    }
    std::vector<cv::Mat> reference;
    {
      cv::VideoCapture cap(path, cv::CAP_FFMPEG);
      cv::Mat frame;
      while (cap.read(frame)) reference.push_back(frame.clone());
    }
    ASSERT_EQ(reference.size(), static_cast<size_t>(kCount));
    for (const Pixels pixels : {Pixels::kGrey, Pixels::kColour}) {
      for (const int every : {1, 3}) {
        SCOPED_TRACE(std::string(pixels == Pixels::kGrey ? "grey" : "colour") + ", every " + std::to_string(every));
        std::string error;
        auto source = OpenSource(path, "", &error, pixels);
        ASSERT_NE(source, nullptr) << error;
        EXPECT_EQ(source->Count(), kCount);
        EXPECT_NEAR(source->Fps(), 25, 1e-9);
        Frame frame;
        int n = 0;
        while (source->Grab(&frame)) {
          EXPECT_EQ(frame.index, n);
          EXPECT_NEAR(frame.t, n / 25.0, 1e-9);
          if (n % every == 0) {
            ASSERT_TRUE(source->Retrieve(&frame)) << source->Error();
            cv::Mat expected = reference[n];
            if (pixels == Pixels::kGrey) cv::cvtColor(expected, expected, cv::COLOR_BGR2GRAY);
            ASSERT_EQ(frame.image.type(), expected.type());
            ASSERT_EQ(frame.image.size(), expected.size());
            cv::Mat diff;
            cv::absdiff(frame.image, expected, diff);
            double largest = 0;
            cv::minMaxLoc(diff.reshape(1), nullptr, &largest);
            EXPECT_LT(cv::mean(diff)[0], 1.0) << "frame " << n;
            EXPECT_LE(largest, 6) << "frame " << n;
          }
          ++n;
        }
        EXPECT_TRUE(source->Error().empty()) << source->Error();
        EXPECT_EQ(n, kCount);
      }
    }
  }
  fs::remove_all(dir);
}

// A grey MJPEG frame is the JPEG decoded grey, exactly: the same pixels as
// OpenCV's imdecode gives for the frame's own packet (read raw through
// OpenCV's capture), also for a frame retrieved after others were skipped
// and into a buffer that held another frame.
TEST(FrameSource, AGreyMjpegFrameIsItsJpegDecodedGrey) {
  const fs::path dir = fs::temp_directory_path() / ("autocal_jpeg_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "mjpg.avi").string();
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> level(0, 255);
  constexpr int kCount = 12;
  {
    cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, cv::Size(96, 72), true);
    ASSERT_TRUE(writer.isOpened());
    for (int f = 0; f < kCount; ++f) {
      cv::Mat frame(72, 96, CV_8UC3);
      for (int y = 0; y < frame.rows; ++y)
        for (int x = 0; x < frame.cols; ++x) frame.at<cv::Vec3b>(y, x) = cv::Vec3b(level(rng), level(rng), level(rng));
      writer << frame;
    }
  }
  std::vector<cv::Mat> expected;
  {
    cv::VideoCapture cap(path, cv::CAP_FFMPEG);
    ASSERT_TRUE(cap.set(cv::CAP_PROP_FORMAT, -1));  // raw packets
    cv::Mat packet;
    while (cap.read(packet)) expected.push_back(cv::imdecode(packet, cv::IMREAD_GRAYSCALE));
  }
  ASSERT_EQ(expected.size(), static_cast<size_t>(kCount));
  for (const int every : {1, 3}) {
    SCOPED_TRACE("every " + std::to_string(every));
    std::string error;
    auto source = OpenSource(path, "", &error, Pixels::kGrey);
    ASSERT_NE(source, nullptr) << error;
    Frame frame;
    int n = 0;
    while (source->Grab(&frame)) {
      if (n % every == 0) {
        ASSERT_TRUE(source->Retrieve(&frame)) << source->Error();
        ASSERT_EQ(frame.image.type(), CV_8UC1);
        ASSERT_EQ(frame.image.size(), expected[n].size());
        EXPECT_EQ(cv::norm(frame.image, expected[n], cv::NORM_INF), 0) << "frame " << n;
      }
      ++n;
    }
    EXPECT_EQ(n, kCount);
  }
  // A frame held compressed (StreamTracker::Need::kJpeg): offered only once
  // libjpeg has read one of the stream's packets, and decoded later to the
  // same pixels.
  {
    std::string error;
    auto source = OpenSource(path, "", &error, Pixels::kGrey);
    ASSERT_NE(source, nullptr) << error;
    Frame frame;
    ASSERT_TRUE(source->Grab(&frame));
    EXPECT_FALSE(source->RetrieveJpeg(&frame)) << "before any packet was read by libjpeg";
    EXPECT_TRUE(frame.jpeg.empty());
    ASSERT_TRUE(source->Retrieve(&frame)) << source->Error();
    JpegDecoder decoder;
    for (int n = 1; source->Grab(&frame); ++n) {
      ASSERT_TRUE(source->RetrieveJpeg(&frame)) << "frame " << n;
      cv::Mat decoded;
      ASSERT_TRUE(decoder.Decode(frame.jpeg.data(), frame.jpeg.size(), Pixels::kGrey, 0, 0, &decoded));
      EXPECT_EQ(cv::norm(decoded, expected[n], cv::NORM_INF), 0) << "frame " << n;
      // And rows of it alone (tracker/motion.h FrameRows): the same pixels
      // there, from bands that start and end inside a row of blocks, at the
      // top, in the middle and at the bottom; the rows outside untouched.
      const int rows = expected[n].rows;
      for (const auto& [from, to] : {std::pair{0, 7}, std::pair{13, 61}, std::pair{rows / 2 - 5, rows / 2 + 30},
                                      std::pair{rows - 19, rows}, std::pair{rows - 1, rows + 40}}) {
        cv::Mat band(expected[n].size(), CV_8UC1, cv::Scalar(77));
        ASSERT_TRUE(decoder.Decode(frame.jpeg.data(), frame.jpeg.size(), Pixels::kGrey, 0, 0, &band, nullptr, from, to));
        const cv::Range inside(from, std::min(to, rows));
        EXPECT_EQ(cv::norm(band.rowRange(inside), expected[n].rowRange(inside), cv::NORM_INF), 0)
            << "frame " << n << ", rows " << from << "–" << to;
        if (from > 0) {
          EXPECT_EQ(cv::countNonZero(band.rowRange(0, from) != 77), 0) << "above row " << from;
        }
        if (to < rows) {
          EXPECT_EQ(cv::countNonZero(band.rowRange(to, rows) != 77), 0) << "below row " << to;
        }
      }
    }
  }
  fs::remove_all(dir);
}

// Fields are numbers as std::stod reads them whole, whatever the fast path.
TEST(Table, ReadsEachFieldAsStodReadsItWhole) {
  const fs::path path = fs::temp_directory_path() / ("autocal_table_" + std::to_string(::getpid()) + ".csv");
  auto read = [&](const std::string& text, Table* table, std::string* error) {
    std::ofstream(path) << text;
    return ReadTable(path.string(), {"t", "a"}, table, error);
  };
  Table table;
  std::string error;
  ASSERT_TRUE(read("t,a\r\n# a comment\n0, 1.5\n1,+2\n\n2,-3e2\n3,0x10\n4,1e-300,", &table, &error)) << error;
  ASSERT_EQ(table.rows.size(), 5u);
  EXPECT_EQ(table.rows[0][1], 1.5);
  EXPECT_EQ(table.rows[1][1], 2.0);
  EXPECT_EQ(table.rows[2][1], -300.0);
  EXPECT_EQ(table.rows[3][1], 16.0);
  EXPECT_EQ(table.rows[4][1], 1e-300);
  EXPECT_EQ(table.lines, (std::vector<int>{3, 4, 6, 7, 8}));
  for (const std::string bad : {"1.5x", "", "1e-400", "1e400", "+-1", "nan", " "}) {
    SCOPED_TRACE("'" + bad + "'");
    table = Table();
    EXPECT_FALSE(read("t,a,b\n0,1,0\n1," + bad + ",0\n", &table, &error));
    EXPECT_NE(error.find(":3: '" + bad + "' in column a is not a finite number"), std::string::npos) << error;
  }
  fs::remove(path);
}

}  // namespace
}  // namespace autocal::tracker
