# cellcal: joint bundle adjustment for robot work cells. One library per source folder, dependencies in one
# direction: problems <- solver <- io <- tools, and problems <- detect <- tools (docs/architecture.md).
# Everything comes from Debian packages; nothing is downloaded.
cmake_minimum_required(VERSION 3.18)
project(cellcal VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d imgproc imgcodecs videoio aruco)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(gflags REQUIRED)
find_package(glog REQUIRED)
# LAPACK (Debian's Ceres brings ATLAS's): the dense inverse of the normal equations' static part.
find_package(LAPACK REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter -Werror)

# Sanitizer builds for CI (setup.sh): CELLCAL_SANITIZE=address,undefined or thread instruments every target;
# CELLCAL_FUZZ=ON (clang) adds coverage instrumentation to the readers and the libFuzzer harnesses of tests/fuzz/.
set(CELLCAL_SANITIZE "" CACHE STRING "sanitizers to build with (address,undefined or thread), empty for none")
option(CELLCAL_FUZZ "Build the libFuzzer harnesses (clang)" OFF)
if(CELLCAL_SANITIZE)
  add_compile_options(-fsanitize=${CELLCAL_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${CELLCAL_SANITIZE})
endif()
# The binary's allocator (tools/allocator.cc): jemalloc with transparent huge pages, not in the sanitizer
# builds, whose runtimes replace malloc themselves.
if(NOT CELLCAL_SANITIZE)
  find_library(CELLCAL_JEMALLOC NAMES jemalloc REQUIRED)
endif()
if(CELLCAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CELLCAL_FUZZ needs clang (CXX=clang++)")
  endif()
endif()

add_subdirectory(problems)
add_subdirectory(solver)
add_subdirectory(detect)
add_subdirectory(io)
add_subdirectory(tools)
option(CELLCAL_BUILD_BENCHMARKS "Build the micro-benchmarks of bench/ (Google Benchmark)" ON)
if(CELLCAL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

option(CELLCAL_BUILD_TESTS "Build the tests" ON)
if(CELLCAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(CELLCAL_FUZZ)
  # Coverage feedback for the fuzzer from the readers and the cell model they build, not from the solver.
  target_compile_options(cellcal_io PRIVATE -fsanitize=fuzzer-no-link)
  target_compile_options(cellcal_problems PRIVATE -fsanitize=fuzzer-no-link)
  add_subdirectory(tests/fuzz)
endif()
