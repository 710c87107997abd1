# The command's code as a library (tests call it too), plus the executable.
add_library(autocal_app acquire.cc commands.cc console.cc export.cc initialize.cc job.cc live.cc pipeline.cc report.cc report_plots.cc
            stage_cache.cc)
add_library(autocal::app ALIAS autocal_app)
target_link_libraries(autocal_app PUBLIC autocal::config autocal::live autocal::ros1 autocal::solver autocal::sim autocal::tracker autocal::bag autocal::plan autocal::robot autocal::model
                      PRIVATE yaml-cpp opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_highgui)
target_compile_definitions(autocal_app PRIVATE AUTOCAL_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
                           AUTOCAL_VERSION="${PROJECT_VERSION}")

add_executable(autocal main.cc)
target_link_libraries(autocal PRIVATE autocal::app CLI11::CLI11)
