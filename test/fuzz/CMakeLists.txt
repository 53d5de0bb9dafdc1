# libFuzzer harnesses of the decoders of outside data (built by scripts/fuzz.sh, not by catkin):
# the core compiled again with clang, AddressSanitizer and UndefinedBehaviorSanitizer.
cmake_minimum_required(VERSION 3.10)
project(livox_surveillance_fuzz C CXX)  # C: PCL pulls in VTK, whose MPI target needs it
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

if(NOT LIVOX_ROOT OR NOT LIVOX_DEVEL)
  message(FATAL_ERROR "give -DLIVOX_ROOT=<checkout> -DLIVOX_DEVEL=<workspace>/devel (scripts/fuzz.sh does)")
endif()

find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs video calib3d photo)
find_package(PCL REQUIRED COMPONENTS common kdtree octree search segmentation registration filters)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(TIFF REQUIRED)
find_library(ROSCPP_SERIALIZATION roscpp_serialization REQUIRED)
find_library(ROSTIME rostime REQUIRED)
find_library(CPP_COMMON cpp_common REQUIRED)

set(SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)

file(GLOB CORE_SOURCES ${LIVOX_ROOT}/src/core/*.cpp)
add_library(core_fuzz STATIC ${CORE_SOURCES})
target_compile_options(core_fuzz PRIVATE ${SANITIZE} -fsanitize=fuzzer-no-link)
target_include_directories(core_fuzz SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_include_directories(core_fuzz PUBLIC ${LIVOX_ROOT}/include)
target_link_libraries(core_fuzz PUBLIC ${OpenCV_LIBS} ${PCL_LIBRARIES} Ceres::ceres yaml-cpp TIFF::TIFF)

function(livox_harness name)
  add_executable(fuzz_${name} fuzz_${name}.cpp ${ARGN})
  target_compile_definitions(fuzz_${name} PRIVATE LIVOX_LIBFUZZER)
  target_compile_options(fuzz_${name} PRIVATE ${SANITIZE} -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${name} core_fuzz)
endfunction()

foreach(h pcd npy csv scene model cloud range_tiff correspondences camera_config params)
  livox_harness(${h})
endforeach()

# Serialized driver messages go through the ROS layer's assembler and checks.
livox_harness(custom ${LIVOX_ROOT}/src/ros/frame_assembler.cpp ${LIVOX_ROOT}/src/ros/conversions.cpp
  ${LIVOX_ROOT}/src/ros/serialized_check.cpp)
target_include_directories(fuzz_custom SYSTEM PRIVATE ${LIVOX_DEVEL}/include)
target_link_libraries(fuzz_custom ${ROSCPP_SERIALIZATION} ${ROSTIME} ${CPP_COMMON})
