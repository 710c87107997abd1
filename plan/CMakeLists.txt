add_library(autocal_plan candidates.cc options.cc planner.cc selection.cc)
add_library(autocal::plan ALIAS autocal_plan)
autocal_fuzz_guided(options.cc)  # read from a config's section
target_link_libraries(autocal_plan PUBLIC autocal::model Eigen3::Eigen)
