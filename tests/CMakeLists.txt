include(GoogleTest)

# One executable per layer; tests are named <layer>/<what> (docs/ARCHITECTURE.md §1: each library's tests are in tests/<library>/).
function(autocal_test name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

autocal_test(base_tests base/base_test.cc)
target_link_libraries(base_tests PRIVATE autocal::base)

autocal_test(model_tests model/kinematics_test.cc model/jacobian_test.cc model/camera_test.cc model/camera_pose_test.cc
             model/lens_test.cc)
target_link_libraries(model_tests PRIVATE autocal::model autocal::sim opencv_calib3d opencv_ccalib)

autocal_test(solver_tests solver/lm_test.cc solver/tip_shift_test.cc solver/section5_test.cc solver/section4_test.cc solver/drift_test.cc
             solver/validation_test.cc solver/time_offset_test.cc solver/weak_tip_test.cc solver/prior_test.cc
             solver/loss_covariance_test.cc
             solver/model_choice_test.cc)
target_link_libraries(solver_tests PRIVATE autocal::solver autocal::sim autocal::plan autocal::config)
target_compile_definitions(solver_tests PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

autocal_test(sim_tests sim/render_test.cc)
target_link_libraries(sim_tests PRIVATE autocal::sim)

autocal_test(tracker_tests tracker/track_test.cc tracker/synthetic_test.cc)
target_link_libraries(tracker_tests PRIVATE autocal::tracker autocal::config autocal::sim opencv_core opencv_imgproc
                      opencv_imgcodecs opencv_videoio)
target_compile_definitions(tracker_tests PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_package(nlohmann_json 3 REQUIRED)  # the ROS 2 fixtures' expected messages
autocal_test(bag_tests bag/bag_test.cc bag/ros2_test.cc)
target_link_libraries(bag_tests PRIVATE autocal::bag autocal::tracker autocal::config autocal::sim autocal::plan yaml-cpp
                      nlohmann_json::nlohmann_json opencv_core)
target_compile_definitions(bag_tests PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

autocal_test(plan_tests plan/planner_test.cc)
target_link_libraries(plan_tests PRIVATE autocal::plan autocal::config)
target_compile_definitions(plan_tests PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_package(urdfdom REQUIRED)  # the URDF test composes the reference from urdfdom directly
autocal_test(robot_tests robot/robot_test.cc robot/urdf_test.cc)
target_link_libraries(robot_tests PRIVATE autocal::robot autocal::config autocal::tracker urdfdom::urdfdom_model)
target_compile_definitions(robot_tests PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

autocal_test(live_tests live/online_test.cc)
target_link_libraries(live_tests PRIVATE autocal::live autocal::config autocal::sim autocal::plan)
target_compile_definitions(live_tests PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

autocal_test(config_tests config/config_test.cc)
target_link_libraries(config_tests PRIVATE autocal::config)
target_compile_definitions(config_tests PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

autocal_test(app_tests app/cli_test.cc app/stereo_arm6_test.cc app/export_test.cc app/lens_export_test.cc app/stage_cache_test.cc
             app/bad_recording_test.cc app/findings_test.cc app/mutation_test.cc app/live_test.cc
             app/initialize_test.cc app/first_contact_test.cc app/dual_arm_test.cc
             app/plan_given_samples_test.cc app/residual_structure_test.cc
             app/prior_check_test.cc app/ros_tools_test.cc app/bag_cli_test.cc)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)  # reads the exported launch file as ROS would
target_link_libraries(app_tests PRIVATE autocal::app autocal::robot opencv_core opencv_calib3d opencv_videoio yaml-cpp
                      PkgConfig::TINYXML2)
target_compile_definitions(app_tests PRIVATE AUTOCAL_BINARY="$<TARGET_FILE:autocal>"
                                             AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(app_tests autocal)

# The simulated-recording tests share one rendered recording: a CTest fixture
# renders it once (RecordingFixture.Render), the RecordingTest cases require it.
add_executable(app_recording_tests app/recording_test.cc)
target_include_directories(app_recording_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(app_recording_tests PRIVATE GTest::gtest_main autocal::config opencv_core opencv_videoio)
target_compile_definitions(app_recording_tests PRIVATE AUTOCAL_BINARY="$<TARGET_FILE:autocal>"
                           AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           AUTOCAL_RECORDING_FIXTURE="${CMAKE_CURRENT_BINARY_DIR}/recording_fixture")
add_dependencies(app_recording_tests autocal)
gtest_discover_tests(app_recording_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "RecordingFixture.*"
                     TEST_LIST recording_fixture_tests PROPERTIES FIXTURES_SETUP app_recording)
gtest_discover_tests(app_recording_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "RecordingTest.*"
                     TEST_LIST recording_tests PROPERTIES FIXTURES_REQUIRED app_recording)

# The README's tour, its commands as written (about five minutes, most of it
# the live loop in real time): given a high cost so that CTest starts it first
# and the other tests run beside it.
add_executable(app_tour_tests app/tour_test.cc)
target_include_directories(app_tour_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(app_tour_tests PRIVATE GTest::gtest_main)
target_compile_definitions(app_tour_tests PRIVATE AUTOCAL_BINARY="$<TARGET_FILE:autocal>"
                                                  AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(app_tour_tests autocal)
gtest_discover_tests(app_tour_tests DISCOVERY_TIMEOUT 60 PROPERTIES COST 100000 TIMEOUT 1800)
