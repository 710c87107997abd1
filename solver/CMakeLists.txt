add_library(autocal_solver lm.cc options.cc calibration.cc prior.cc covariance.cc tip_uncertainty.cc identifiability.cc validation.cc model_choice.cc drift.cc incremental.cc problem.h options.h)
add_library(autocal::solver ALIAS autocal_solver)
autocal_fuzz_guided(options.cc)  # read from a config's section
target_link_libraries(autocal_solver PUBLIC autocal::model Eigen3::Eigen PRIVATE Threads::Threads)
