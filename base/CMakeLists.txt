# The ground floor (docs/ARCHITECTURE.md): what every library shares, and
# nothing of the calibration itself. No dependency but the threads library.
add_library(autocal_base numbers.cc workers.cc)
add_library(autocal::base ALIAS autocal_base)
target_include_directories(autocal_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(autocal_base PUBLIC Threads::Threads)
