add_library(autocal_sim options.cc samples.cc render.cc recording.cc motion.cc move.cc)
add_library(autocal::sim ALIAS autocal_sim)
autocal_fuzz_guided(options.cc)  # read from a config's section
target_link_libraries(autocal_sim PUBLIC autocal::model Eigen3::Eigen opencv_core
                      PRIVATE opencv_imgproc opencv_videoio Threads::Threads)
