add_executable(autocal main.cc commands.cc)
target_link_libraries(autocal PRIVATE autocal::config autocal::solver autocal::sim autocal::model
                      CLI11::CLI11)
target_compile_definitions(autocal PRIVATE AUTOCAL_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")
