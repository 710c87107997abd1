add_library(autocal_tracker tracker.cc)
add_library(autocal::tracker ALIAS autocal_tracker)
target_link_libraries(autocal_tracker PUBLIC autocal::model Eigen3::Eigen
                      PRIVATE opencv_core opencv_imgproc opencv_videoio Threads::Threads)
