#!/usr/bin/env bash
# autocal's set-up: installs the Debian packages that are missing (only those),
# configures and builds out of tree in build/, then either runs the main job or
# the tests. Idempotent: with everything in place it only re-runs the build.
#
#   ./dev.sh run [ARGS…]   build, then `autocal run ARGS…` (no ARGS: the built-in default)
#   ./dev.sh test          build, then the test suite (CTest); then the same suite built with
#                          AddressSanitizer + UndefinedBehaviorSanitizer (clang, build-asan/), with
#                          a 30-second smoke run of each libFuzzer target (docs/RELIABILITY.md)
#   ./dev.sh build         build only
set -euo pipefail
cd "$(dirname "$0")"

packages=(g++ make cmake pkg-config libeigen3-dev libyaml-cpp-dev libcli11-dev libgtest-dev libopencv-dev
          nlohmann-json3-dev libcpp-httplib-dev libssl-dev zlib1g-dev libbrotli-dev
          liburdfdom-dev libavformat-dev libavcodec-dev libswscale-dev libjpeg-dev
          librosbag-storage-dev libsensor-msgs-dev librcpputils-dev librcutils-dev libament-index-cpp-dev
          libroscpp-dev libtrajectory-msgs-dev
          libsqlite3-dev libzstd-dev liblz4-dev libtinyxml2-dev)
# ROS 1 bags are read with Debian's rosbag_storage (its headers include
# pluginlib's, which need the three ROS 2 utility headers); ROS 2 bags with
# SQLite, zstd and lz4. The live loop's ROS robot (ros1/) is roscpp's.
# The sanitizer and fuzzing build of `test` needs clang and its runtimes; the
# bag tests write their bags with ROS's own python3-rosbag and ffmpeg.
# The ROS tools tests (tests/app/ros_tools_test.cc) run a real roscore,
# robot_state_publisher and stereo_image_proc (whose nodelet plugins need the
# image_proc and nodelet packages' files); the live loop's ROS tests
# (Live.*Ros*) run `autocal live` and `autocal sim-robot --ros` beside a
# roscore.
[ "${1:-}" = test ] && packages+=(clang libclang-rt-dev python3-rosbag python3-sensor-msgs ffmpeg
                                  python3-roslaunch python3-rosmaster python3-tf2-ros ros-robot-state-publisher iproute2
                                  ros-stereo-image-proc libstereo-image-proc-dev libimage-proc-dev libnodeletlib-tools
                                  python3-yaml python3-numpy)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "dev.sh: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

build=${AUTOCAL_BUILD_DIR:-build}
# The benchmarks are built only on request (docs/PERFORMANCE.md: configure
# with -DAUTOCAL_BUILD_BENCH=ON); CI and the two commands never need them.
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DAUTOCAL_BUILD_BENCH=OFF
fi
cmake --build "$build" -j2

case "${1:-}" in
  run)
    shift
    exec "$build/app/autocal" run "$@"
    ;;
  test)
    (cd "$build" && ctest --output-on-failure -j2)
    # The same suite under ASan + UBSan, and the fuzz smoke runs. Left out
    # there, because they render and track whole recordings (up to ten
    # minutes each under the sanitizers) and run in the plain build above:
    # the README's tour (which runs the live loop too) and the tests
    # after it (the fisheye head's, 400 s there, and the rational head's among them). The tracker runs under the sanitizers in the
    # synthetic and recording tests. Also left out: the live loop's tests,
    # for their time (the simulated robot's clock waits for its renders, so
    # they pass there, but at 2-3 minutes each); the protocol, client, socket
    # and sim-robot tests do run there. And the bag tests that track a
    # rendered recording (BagTest.*, BagCli.*: each renders its own, two
    # minutes under the sanitizers); the ROS 2 readers' and writers' tests and
    # the bag fuzzer do run. And two statistical tests, each many solves or
    # plans of code the sanitizers see in the tests beside them (a minute
    # between them there): TimeOffset.TheFramesOfOneMoveShareTheirError…
    # and Planner.BeatsRandomConfigurations…; and the two model-choice
    # tests that fit every lens (two minutes each there): the two beside
    # them fit the pinholes and a fisheye there.
    asan=${AUTOCAL_ASAN_BUILD_DIR:-build-asan}
    if [ ! -f "$asan/CMakeCache.txt" ]; then
      # Line tables are all a sanitizer's report needs (file and line of each
      # frame); full debug info made the build about a fifth slower.
      CC=clang CXX=clang++ cmake -S . -B "$asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAUTOCAL_SANITIZE=ON \
        -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" \
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" \
        -DAUTOCAL_FUZZ=ON -DAUTOCAL_BUILD_BENCH=OFF
    fi
    cmake --build "$asan" -j2
    cd "$asan"
    exec ctest --output-on-failure -j2 \
      -E '^(Tour\..*|AppCli\.RunReusesFinishedStages|AppCli\.ARecordingWhoseJointLogIs40MillisecondsOffGivesItsClocks|AppCli\.ARecordingWhoseClockDriftsGivesItsRate|RecordingTest\.SameConfigAndSeedGiveIdenticalFiles|TrackerDefaultRecording\.FindsEveryVisibleTipAndNoHiddenOne|TrackerHardRecording\.DistractorAndNoise|TrackerSoftRecording\..*|TrackerDimCorners\..*|TrackerUr5Recording\..*|TrackerFixedCameras\..*|TrackerFisheyeRecording\..*|TrackerRationalRecording\..*|TrackerMotion\..*|Live\..*|BagTest\..*|BagCli\..*|TimeOffset\.TheFramesOfOneMoveShareTheirErrorAndTheStdsSaySo|Planner\.BeatsRandomConfigurationsFromTheSameCandidates|ModelChoice\.EachLensIsChosenFromItsOwnData|ModelChoice\.AModelTooSimpleIsNamed)$'
    ;;
  build)
    ;;
  *)
    echo "usage: ./dev.sh run [CONFIG] | ./dev.sh test | ./dev.sh build" >&2
    exit 2
    ;;
esac
