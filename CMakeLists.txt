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
option(AUTOCAL_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AUTOCAL_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio video bgsegm calib3d ccalib highgui)

add_compile_options(-Wall -Wextra -Wpedantic)
if(AUTOCAL_SANITIZE)
  # Every error stops the program (no recovery), so a test that trips a
  # sanitizer fails. docs/RELIABILITY.md.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(AUTOCAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "AUTOCAL_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
endif()
# Coverage instrumentation for the fuzzers' guidance, in the files that read
# user input (each library names its own), so that the fuzzers are guided by
# the readers' code and not only by their own small files. Not everywhere:
# the counters it adds are shared by every thread, and two threads running
# the same instrumented loop (the planner's) ran three times slower than one.
function(autocal_fuzz_guided)
  if(AUTOCAL_FUZZ)
    set_source_files_properties(${ARGN} PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
  endif()
endfunction()

# One library per layer (docs/ARCHITECTURE.md); each links only the layers below it.
add_subdirectory(base)
add_subdirectory(model)
add_subdirectory(solver)
add_subdirectory(sim)
add_subdirectory(bag)
add_subdirectory(tracker)
add_subdirectory(plan)
add_subdirectory(robot)
add_subdirectory(live)
add_subdirectory(ros1)
add_subdirectory(config)
add_subdirectory(app)

if(AUTOCAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(AUTOCAL_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
if(AUTOCAL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
