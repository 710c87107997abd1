# Benchmarks: built with the project, never run by CTest (see docs/PERFORMANCE.md).
include_directories(${PROJECT_SOURCE_DIR})
add_executable(autocal_bench_solve solve_bench.cc)
target_link_libraries(autocal_bench_solve PRIVATE autocal::solver autocal::sim)

add_executable(autocal_bench_model_choice model_choice_bench.cc)
target_link_libraries(autocal_bench_model_choice PRIVATE autocal::config autocal::plan autocal::solver autocal::sim)
target_compile_definitions(autocal_bench_model_choice PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(autocal_bench_accuracy accuracy_bench.cc)
target_link_libraries(autocal_bench_accuracy PRIVATE autocal::config autocal::plan autocal::solver autocal::sim)
target_compile_definitions(autocal_bench_accuracy PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The Ceres comparison is bench-only: the project builds and tests without Ceres.
find_package(Ceres QUIET)
if(Ceres_FOUND)
  add_executable(autocal_bench_ceres ceres_bench.cc)
  target_link_libraries(autocal_bench_ceres PRIVATE autocal::config autocal::solver autocal::sim Ceres::ceres)
  target_compile_definitions(autocal_bench_ceres PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
else()
  message(STATUS "Ceres not found: bench/ceres_bench.cc is not built (apt-get install libceres-dev)")
endif()

add_executable(autocal_bench_render render_bench.cc)
target_link_libraries(autocal_bench_render PRIVATE autocal::config autocal::sim opencv_core opencv_videoio)
target_compile_definitions(autocal_bench_render PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(autocal_bench_track track_bench.cc)
target_link_libraries(autocal_bench_track PRIVATE autocal::config autocal::sim autocal::tracker opencv_core
                      opencv_videoio Threads::Threads)
target_compile_definitions(autocal_bench_track PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(autocal_bench_plan plan_bench.cc)
target_link_libraries(autocal_bench_plan PRIVATE autocal::config autocal::plan autocal::solver autocal::sim opencv_core
                      opencv_calib3d)
target_compile_definitions(autocal_bench_plan PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(autocal_bench_live live_bench.cc)
target_link_libraries(autocal_bench_live PRIVATE autocal::config autocal::plan autocal::solver autocal::sim
                      autocal::tracker opencv_core opencv_imgproc opencv_videoio)
target_compile_definitions(autocal_bench_live PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(autocal_bench_drift drift_bench.cc)
target_link_libraries(autocal_bench_drift PRIVATE autocal::config autocal::plan autocal::solver autocal::sim)
target_compile_definitions(autocal_bench_drift PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(autocal_bench_points points_bench.cc)
target_link_libraries(autocal_bench_points PRIVATE autocal::config autocal::solver autocal::sim)
target_compile_definitions(autocal_bench_points PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(autocal_bench_motion motion_bench.cc motion_rendered.cc)
target_link_libraries(autocal_bench_motion PRIVATE autocal::config autocal::plan autocal::solver autocal::sim opencv_core
                      opencv_calib3d)
target_compile_definitions(autocal_bench_motion PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(autocal_bench_board rendered_board.cc)
target_link_libraries(autocal_bench_board PRIVATE autocal::config autocal::plan autocal::solver autocal::sim opencv_core
                      opencv_imgproc opencv_calib3d opencv_videoio)
target_compile_definitions(autocal_bench_board PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The live loop's latency on a ROS robot (bench/ros/latency.sh runs it beside
# `autocal sim-robot --ros` and a roscore): where the build has roscpp.
if(AUTOCAL_HAVE_ROSCPP)
  add_executable(autocal_bench_ros_latency ros_latency.cc)
  target_link_libraries(autocal_bench_ros_latency PRIVATE autocal::config autocal::ros1 autocal::tracker
                        autocal::robot)
  target_compile_definitions(autocal_bench_ros_latency PRIVATE AUTOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
