add_library(autocal_plan options.cc planner.cc)
add_library(autocal::plan ALIAS autocal_plan)
target_link_libraries(autocal_plan PUBLIC autocal::model autocal::solver Eigen3::Eigen PRIVATE Threads::Threads)
