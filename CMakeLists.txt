cmake_minimum_required(VERSION 3.16)
project(autocal VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AUTOCAL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AUTOCAL_BUILD_BENCH "Build the benchmarks in bench/" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio video bgsegm calib3d)

add_compile_options(-Wall -Wextra -Wpedantic)

# One library per layer (DESIGN.md §2); each links only the layers below it.
add_subdirectory(model)
add_subdirectory(solver)
add_subdirectory(sim)
add_subdirectory(tracker)
add_subdirectory(config)
add_subdirectory(app)

if(AUTOCAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(AUTOCAL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
