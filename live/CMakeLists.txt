# The live loop (docs/ARCHITECTURE.md): a robot's interface and the TCP
# robot, the cameras' capture, the online calibration, the drift watch and
# the acquisition that composes them. Above solver, tracker, plan and robot;
# below config and app.
add_library(autocal_live options.cc tcp_robot.cc capture.cc online.cc drift_watch.cc acquire.cc)
add_library(autocal::live ALIAS autocal_live)
autocal_fuzz_guided(options.cc)  # read from a config's section
target_link_libraries(autocal_live PUBLIC autocal::model autocal::solver autocal::tracker autocal::plan autocal::robot
                      opencv_core PRIVATE opencv_highgui opencv_imgproc Threads::Threads)
