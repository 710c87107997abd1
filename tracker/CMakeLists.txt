add_library(autocal_tracker background.cc detect.cc options.cc source.cc stream.cc table.cc tracker.cc)
add_library(autocal::tracker ALIAS autocal_tracker)
target_link_libraries(autocal_tracker PUBLIC autocal::model Eigen3::Eigen opencv_core
                      PRIVATE opencv_imgproc opencv_imgcodecs opencv_videoio opencv_video opencv_bgsegm
                              Threads::Threads)
