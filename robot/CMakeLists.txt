# The robot protocol's client, and the simulated robot and cameras served over
# loopback (docs/ARCHITECTURE.md §1: robot/ depends on model and sim).
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(urdfdom REQUIRED)  # Debian's liburdfdom-dev: `autocal import urdf`

add_library(autocal_robot socket.cc protocol.cc client.cc sim_robot_options.cc sim_robot.cc urdf.cc)
add_library(autocal::robot ALIAS autocal_robot)
autocal_fuzz_guided(urdf.cc sim_robot_options.cc)
target_link_libraries(autocal_robot PUBLIC autocal::model autocal::sim
                      PRIVATE nlohmann_json::nlohmann_json PkgConfig::HTTPLIB opencv_core opencv_imgcodecs
                              Threads::Threads urdfdom::urdfdom_model)
