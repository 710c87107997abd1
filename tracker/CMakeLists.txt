add_library(autocal_tracker background.cc bag_source.cc detect.cc jpeg.cc refine.cc motion.cc options.cc source.cc stream.cc stream_camera.cc
            stream_log.cc stream_samples.cc table.cc tracker.cc)
add_library(autocal::tracker ALIAS autocal_tracker)
autocal_fuzz_guided(table.cc source.cc options.cc)  # the joint log's and frame times' readers
# Video files are decoded with FFmpeg's libraries directly (source.cc says why).
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)
# MJPEG frames are decoded grey by libjpeg-turbo directly (jpeg.h).
find_package(JPEG REQUIRED)
target_link_libraries(autocal_tracker PUBLIC autocal::model Eigen3::Eigen opencv_core
                      PRIVATE autocal::bag opencv_imgproc opencv_imgcodecs opencv_videoio opencv_video opencv_bgsegm
                              PkgConfig::LIBAV JPEG::JPEG Threads::Threads)
