add_library(autocal_plan candidates.cc options.cc planner.cc selection.cc)
add_library(autocal::plan ALIAS autocal_plan)
target_link_libraries(autocal_plan PUBLIC autocal::model Eigen3::Eigen PRIVATE Threads::Threads)
