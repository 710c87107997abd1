# The ground floor (docs/ARCHITECTURE.md): what every library shares, and
# nothing of the calibration itself. No dependency.
add_library(autocal_base numbers.cc)
add_library(autocal::base ALIAS autocal_base)
target_include_directories(autocal_base PUBLIC ${PROJECT_SOURCE_DIR})
