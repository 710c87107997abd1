add_library(autocal_config error.cc samples_csv.cc sections.cc rig_yaml.cc simulate_yaml.cc experiment.cc result.cc)
add_library(autocal::config ALIAS autocal_config)
autocal_fuzz_guided(error.cc samples_csv.cc sections.cc rig_yaml.cc simulate_yaml.cc experiment.cc result.cc)
target_link_libraries(autocal_config PUBLIC autocal::model autocal::solver autocal::sim autocal::tracker autocal::plan autocal::robot autocal::live
                      PRIVATE yaml-cpp)
