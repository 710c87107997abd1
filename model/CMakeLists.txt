add_library(autocal_model rig.cc chain.cc camera.cc camera_model.cc fisheye.cc ball.cc loop.cc body.cc axes.cc camera_pose.cc trajectory.cc)
add_library(autocal::model ALIAS autocal_model)
autocal_fuzz_guided(rig.cc camera_pose.cc trajectory.cc)  # what the readers build from a file
target_include_directories(autocal_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(autocal_model PUBLIC autocal::base Eigen3::Eigen)
